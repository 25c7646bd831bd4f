// The sequence CSV reader (extract/train/eval/predict inputs).
#include "fuzz/fuzz_input.h"
#include "wristcompass/csv.h"
#include "wristcompass/sequence.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto paths = wc::fuzz::WriteFiles(data, size, {"data.csv"});
  wc::Dataset dataset;
  std::string error;
  wc::ReadSequenceCsv(paths[0], &dataset, &error);
  return 0;
}
