// SIFT features and sequential matches by OpenCV, written in COLMAP's import
// formats, so that COLMAP verifies the matches and maps without its own
// extraction and FLANN matching (most of its time on 480 x 480 keyframes).
//
// Files, in workdir: features/<image>.txt ("N 128", then per feature "x y
// scale orientation d1 .. d128": x, y in COLMAP's pixel convention, the
// centre of the top-left pixel at 0.5, 0.5; d as RootSIFT scaled to bytes,
// COLMAP's own normalisation) for `colmap feature_importer`, and matches.txt
// (per pair "a.jpg b.jpg", one "i j" line per match, a blank line) for
// `colmap matches_importer --match_type raw`.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace wc::label {

struct SiftMatchOptions {
  int max_features = 8192;           // the strongest features of each image
  double contrast_threshold = 0.02;  // OpenCV's SIFT contrastThreshold
  // COLMAP's sequential pairs: each image with the next `overlap` ones and,
  // with `quadratic`, the ones 2^k after it for k < overlap.
  int overlap = 6;
  bool quadratic = true;
  // COLMAP's matching tests, on the angle between RootSIFT descriptors
  // (radians): the best at most max_distance and below max_ratio times the
  // second best, both ways (cross check).
  double max_distance = 0.7, max_ratio = 0.8;
};

// The pairs (i < j) of n images in sequence, in order.
std::vector<std::pair<int, int>> SequentialPairs(int n, int overlap, bool quadratic);

// Features of every image in workdir/images (sorted by name; masked by
// masks/<image>.png, zero pixels excluded, when `masks`), and the matches of
// the sequential pairs. `features` (optional) gets the count per image.
bool WriteSiftMatches(const std::string& workdir, bool masks, const SiftMatchOptions& options,
                      std::vector<int>* features, std::string* error);

}  // namespace wc::label
