// One `convert --from` reader, chosen at compile time: WC_FUZZ_FORMAT names
// it and WC_FUZZ_FILES lists the files an input is split into (see
// fuzz_input.h); WC_FUZZ_INPUTS says which of them are passed to ReadFormat
// (a folder is passed for readers that take one).
#include "fuzz/fuzz_input.h"
#include "wristcompass/formats.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto paths = wc::fuzz::WriteFiles(data, size, {WC_FUZZ_FILES});
  std::vector<std::string> inputs;
  for (const std::string& input : {WC_FUZZ_INPUTS})
    inputs.push_back(wc::fuzz::ScratchDir() + "/" + input);
  wc::FormatOptions options;
  options.mano_j0_left = {0.09, 0.005, 0.006};  // HaWoR needs the MANO root joint
  options.mano_j0_right = {-0.09, 0.005, 0.006};
  wc::Dataset dataset;
  wc::ReadReport report;
  std::string error;
  wc::ReadFormat(WC_FUZZ_FORMAT, inputs, options, &dataset, &report, &error);
  return 0;
}
