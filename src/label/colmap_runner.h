// Driving Debian's COLMAP (3.8, CPU) as a subprocess: the three steps of a
// sequential reconstruction with the project's choices, and reading back the
// models it wrote. Internal to the label concern.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "wristcompass/geometry.h"
#include "wristcompass/vision.h"

namespace wc::label {

// Runs `argv` (argv[0] looked up on PATH), its stdout and stderr appended to
// `log_path`. False with "<what> failed (exit N): <last line of the log>" or
// "cannot run <argv[0]>".
bool RunLogged(const std::vector<std::string>& argv, const std::string& log_path,
               const std::string& what, std::string* error);

// COLMAP's camera for frames of this size: model name and its parameters in
// COLMAP's pixel convention (centre of the top-left pixel at 0.5, 0.5).
struct ColmapCamera {
  std::string model;
  std::vector<double> params;
  bool fixed = false;  // held fixed in bundle adjustment
};
// `known` intrinsics are held fixed; otherwise k (the field-of-view guess) is
// the start of a SIMPLE_RADIAL camera that bundle adjustment refines.
ColmapCamera ToColmapCamera(const Intrinsics& k, bool known);

struct ColmapJob {
  std::string colmap = "colmap";
  std::string workdir;  // holds images/, masks/ (optional), db.db, sparse/
  bool masks = false;
  ColmapCamera camera;
  int threads = 1, max_image_size = 1280;
  int overlap = 6;  // sequential matching: each image with the next ones
  // OpenCV's SIFT and matches (sift_matches.h), imported into COLMAP, in
  // place of its feature_extractor and sequential_matcher.
  bool opencv_sift = false;
};
// feature_extractor, sequential_matcher, mapper (or OpenCV's features and
// matches, feature_importer, matches_importer, mapper); `stage` is called
// before each stage.
bool RunSequentialSfm(const ColmapJob& job, const std::function<void(const std::string&)>& stage,
                      std::string* error);

// One reconstructed model, as read from COLMAP's text export.
struct ColmapModel {
  std::map<int64_t, Mat3> cam_R_world;  // by the trailing number of the image name
  int64_t points = 0;
  double mean_reprojection_px = 0;  // over all observations
};
// Exports every model under workdir/sparse to text and reads them; the models
// are returned largest (most images) first. An empty list is not an error.
bool ReadColmapModels(const ColmapJob& job, std::vector<ColmapModel>* models, std::string* error);

}  // namespace wc::label
