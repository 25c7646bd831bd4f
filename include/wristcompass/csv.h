// The project's own CSV files: the WristCompass sequence CSV
// (shared/spec/wristcompass-csv.md: both hands' joints and world_R_cam per
// frame) and the visual track CSV (each frame's visual increment). Readers
// name the file, line and column of what is wrong; writers are atomic.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "wristcompass/motion.h"
#include "wristcompass/sequence.h"

namespace wc {

// Reads a WristCompass sequence CSV. Columns may be in any order; rows of one
// video need not be contiguous (videos keep the order of first appearance).
// Without a `video` column the file is one video named after the file (its
// name without directory and extension). Errors read
// "<path>:<line>: column '<name>': <what>". On failure `out` is untouched.
bool ReadSequenceCsv(const std::string& path, Dataset* out, std::string* error);

struct CsvWriteOptions {
  bool write_ground_truth = true;  // the qw,qx,qy,qz columns
  bool write_extras = true;        // Dataset::extra_columns
  // Extra numeric columns appended after everything else, one value per frame
  // in dataset order (NaN writes an empty field), e.g. "spread_deg".
  std::vector<std::pair<std::string, std::vector<double>>> appended;
};
// Writes atomically (temporary file, then rename): a failure never leaves a
// half-written `path`.
bool WriteSequenceCsv(const std::string& path, const Dataset& data, const CsvWriteOptions& options,
                      std::string* error);
inline bool WriteSequenceCsv(const std::string& path, const Dataset& data, std::string* error) {
  return WriteSequenceCsv(path, data, CsvWriteOptions(), error);
}

// Visual track CSV, one row per frame:
//   video,frame,time,valid,qw,qx,qy,qz,keyframe,tracked,inliers,residual_deg,spread,confidence
// with q = prev_R_cam (scalar first). Written atomically.
bool WriteVisualCsv(const std::string& path, const std::vector<VisualTrack>& tracks,
                    std::string* error);
// Errors read "<path>:<line>: <what>"; on failure `out` is untouched.
bool ReadVisualCsv(const std::string& path, std::vector<VisualTrack>* out, std::string* error);

}  // namespace wc
