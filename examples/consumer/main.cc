// A program outside the project, built against the installed package only
// (examples/consumer/CMakeLists.txt, or pkg-config): simulate two short
// videos, predict them with the installed default model, evaluate.
#include <cstdio>
#include <string>

#include <wristcompass/wristcompass.h>

int main() {
  std::string error;
  wc::SimParams params;
  if (!wc::SimPreset("taco", &params)) return 1;
  params.subjects = 1;
  params.videos = 2;
  params.min_seconds = params.max_seconds = 2.0;
  wc::Dataset data;
  wc::Model model;
  if (!wc::Simulate(params, 7, &data, &error) ||
      !wc::Model::Load(wc::DefaultModelPath(), &model, &error)) {
    std::fprintf(stderr, "consumer: %s\n", error.c_str());
    return 1;
  }
  const wc::Dataset predicted = wc::PredictDataset(model, data);
  wc::EvalReport report;
  if (!wc::Evaluate(data, predicted, &report, &error)) {
    std::fprintf(stderr, "consumer: %s\n", error.c_str());
    return 1;
  }
  std::printf("wristcompass %s, model %s: %d frames, median %.2f deg (constant %.2f)\n",
              wc::Version(), wc::DefaultModelPath().c_str(), report.frames, report.median_deg,
              report.constant_median_deg);
  return report.frames > 0 ? 0 : 1;
}
