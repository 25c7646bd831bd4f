// The one type every stage speaks: a Dataset of video Sequences, each a list of
// Frames holding both hands' 21 joints in the camera frame and, optionally, the
// ground-truth camera orientation world_R_cam, and the operations on whole
// datasets. Read and written as the WristCompass sequence CSV (csv.h); frame
// rates in resample.h, train/validation splits in splits.h.
//
// Error handling, project-wide: a function that can fail on user input returns
// bool and fills `std::string* error` with one line naming the file, line and
// column (or frame) and what was wrong. It never aborts or throws to the caller.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "wristcompass/geometry.h"

namespace wc {

constexpr int kJointsPerHand = 21;  // MediaPipe / OpenPose order, 0 = wrist

// One hand in one frame, camera frame, metres. Invariant: a joint nobody set
// is NaN (by construction), so a hand that is not `present`, or a joint a
// format does not carry, never reads as a position.
struct Hand {
  bool present = false;
  std::array<Vec3, kJointsPerHand> joints = NaNJoints();
  const Vec3& wrist() const { return joints[0]; }
  static std::array<Vec3, kJointsPerHand> NaNJoints() {
    std::array<Vec3, kJointsPerHand> joints;
    joints.fill(Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
    return joints;
  }
};

struct Frame {
  int64_t index = 0;  // frame index in the source video (strictly increasing)
  double time = 0.0;  // seconds from the video's start
  Hand right, left;
  std::optional<Mat3> world_R_cam;  // ground truth or prediction
  // This frame's own activity label where it differs from its video's
  // (Sequence::activity): long videos carry one label per action segment.
  std::optional<std::string> activity;
  // Columns the reader did not recognise, kept verbatim (aligned with
  // Dataset::extra_columns) so that tools pass user data through.
  std::vector<std::string> extras;
};

struct Sequence {
  std::string video;     // unique within a Dataset
  std::string subject;   // may be empty
  std::string activity;  // may be empty; the first frame's label
  std::vector<Frame> frames;
  // The label of frame f of this video: its own, else the video's.
  const std::string& ActivityOf(const Frame& f) const {
    return f.activity ? *f.activity : activity;
  }
};

struct Dataset {
  std::vector<Sequence> sequences;
  // True when only the wrists (joint 0) are known: the CSV then carries only
  // r0_* and l0_*, and 126-D features are unavailable.
  bool wrists_only = false;
  std::vector<std::string> extra_columns;

  size_t NumFrames() const;
  // Index of the sequence with this video id, or -1.
  int Find(const std::string& video) const;
  // Checks the invariants the readers enforce (unique videos, non-empty,
  // strictly increasing frame indices, finite values, rotations orthonormal).
  bool IsValid(std::string* error) const;
};

// Appends `more`'s videos to `data` (e.g. simulated videos beside real ones).
// False naming the first video id both hold. The result is wrists-only when
// either is; extra columns are kept only when both have the same ones.
bool AppendDataset(const Dataset& more, Dataset* data, std::string* error);

// Ground truth into tracks: each frame of `tracks` gets the world_R_cam of the
// frame with the same video and index in `truth`, or none (rotations `tracks`
// had are dropped); a track video without a subject or activity takes its
// labels' (a dataset's labels name the participant). Returns the number of
// frames labelled; videos of `truth` absent from `tracks` are counted in
// *unmatched_videos.
int64_t JoinGroundTruth(const Dataset& truth, Dataset* tracks, int* unmatched_videos);

// The sub-dataset with the given sequence indices (copies).
Dataset Subset(const Dataset& data, const std::vector<int>& sequences);

// Camera centres in a world, metres: video -> frame index -> centre (e.g.
// HD-EPIC's positions.csv, read by ReadCentresCsv in formats.h).
using CentreTable = std::map<std::string, std::map<int64_t, Vec3>>;

}  // namespace wc
