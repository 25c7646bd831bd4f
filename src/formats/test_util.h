// Helpers for the format tests: scratch folders, files from strings, and an
// independent quaternion formula to check readers against.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "testing/scratch_dir.h"
#include "wristcompass/geometry.h"

namespace wc::formats::testing {

using ::wc::test::ScratchDir;

inline std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Hamilton quaternion (scalar first) to matrix, written out independently of
// the library so that a reader using the wrong order or a transpose fails.
inline Mat3 Hamilton(double w, double x, double y, double z) {
  Mat3 R;
  R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y), 2 * (x * y + w * z),
      1 - 2 * (x * x + z * z), 2 * (y * z - w * x), 2 * (x * z - w * y), 2 * (y * z + w * x),
      1 - 2 * (x * x + y * y);
  return R;
}

// A unit quaternion with four distinct components, and a second one: read in
// the wrong order or transposed they give clearly different rotations.
constexpr double kQw = 0.5, kQx = 0.5, kQy = 0.7, kQz = 0.1;
constexpr double kPw = 0.8, kPx = 0.0, kPy = 0.36, kPz = -0.48;

inline double AngleDeg(const Mat3& A, const Mat3& B) { return GeodesicDistanceDeg(A, B); }

}  // namespace wc::formats::testing
