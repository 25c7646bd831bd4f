// --camera files: EPIC Fields JSON, COLMAP cameras.txt, Aria calibration.
#include "fuzz/fuzz_input.h"
#include "wristcompass/vision.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // The reader picks the parser by content and by name: alternate the names.
  static const char* kNames[] = {"camera.json", "cameras.txt", "online_calibration.jsonl"};
  const char* name = kNames[size % 3];
  const auto paths = wc::fuzz::WriteFiles(data, size, {name});
  wc::CameraCalibration camera;
  std::string error;
  wc::ReadCameraFile(paths[0], &camera, &error);
  return 0;
}
