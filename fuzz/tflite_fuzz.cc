// The TFLite flatbuffer reader and its validation (no file: bytes in memory).
#include <cstdint>
#include <string>

#include "vision/tflite_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  wc::vision::Model model;
  std::string error;
  wc::vision::ParseTfliteModel(data, size, "fuzz.tflite", &model, &error);
  return 0;
}
