// The visual rotation track CSV (extract --visual-out, predict --visual).
#include "fuzz/fuzz_input.h"
#include "wristcompass/csv.h"
#include "wristcompass/motion.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto paths = wc::fuzz::WriteFiles(data, size, {"visual.csv"});
  std::vector<wc::VisualTrack> tracks;
  std::string error;
  wc::ReadVisualCsv(paths[0], &tracks, &error);
  return 0;
}
