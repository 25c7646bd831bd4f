// A program outside the project, built against the installed package only
// (examples/consumer/CMakeLists.txt, or pkg-config). With a video: the whole
// pipeline (RunVideo, as `wristcompass run`) and how many frames got a
// rotation. Without: simulate two short videos, predict them with the
// installed default model, evaluate.
#include <cstdio>
#include <string>

#include <wristcompass/wristcompass.h>

// The README's example: a video to world_R_cam on every decoded frame.
int RunOnVideo(const char* video) {
  wc::Model model;
  wc::RunResult result;
  std::string error;
  if (!wc::Model::Load(wc::DefaultModelPath(), &model, &error) ||
      !wc::RunVideo(video, &model, wc::RunOptions(), {}, &result, &error)) {
    std::fprintf(stderr, "consumer: %s\n", error.c_str());
    return 1;
  }
  std::printf("consumer: %s: %lld of %zu frames with a rotation\n", result.video.c_str(),
              static_cast<long long>(result.stats.with_rotation), result.rotations.frames.size());
  return result.stats.with_rotation > 0 ? 0 : 1;
}

int main(int argc, char** argv) {
  if (argc > 1) return RunOnVideo(argv[1]);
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
