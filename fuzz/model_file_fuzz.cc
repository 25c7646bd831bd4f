// The .wcm model file reader (Model::Load).
#include "fuzz/fuzz_input.h"
#include "wristcompass/model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto paths = wc::fuzz::WriteFiles(data, size, {"model.wcm"});
  wc::Model model;
  std::string error;
  wc::Model::Load(paths[0], &model, &error);
  return 0;
}
