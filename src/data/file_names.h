// What a file's name says: its stem, and the frame number it carries.
// Internal to the library; one definition for every reader that numbers
// frames by file name (image folders, EPIC Fields, WiLoR/HaMeR, COLMAP).
#pragma once

#include <cstdint>
#include <string>

namespace wc {

// Base name without folder and extension ("a/b/frame_0001.jpg" -> "frame_0001").
std::string FileStem(const std::string& path);
// The last run of digits in the stem ("frame_0000000001.jpg" -> 1,
// "img_12_v2.png" -> 2); false when there is none or it has over 18 digits.
bool TrailingInteger(const std::string& name, int64_t* v);

}  // namespace wc
