// The .npy reader (TACO extrinsics and other NumPy arrays).
#include "formats/io_util.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto paths = wc::fuzz::WriteFiles(data, size, {"array.npy"});
  wc::formats::NpyArray array;
  std::string error;
  wc::formats::ReadNpy(paths[0], &array, &error);
  return 0;
}
