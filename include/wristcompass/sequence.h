// The one type every stage speaks: a Dataset of video Sequences, each a list of
// Frames holding both hands' 21 joints in the camera frame and, optionally, the
// ground-truth camera orientation world_R_cam. Read and written as the
// WristCompass sequence CSV (shared/spec/wristcompass-csv.md).
//
// Error handling, project-wide: a function that can fail on user input returns
// bool and fills `std::string* error` with one line naming the file, line and
// column (or frame) and what was wrong. It never aborts or throws to the caller.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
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

// ---- Frame rate -----------------------------------------------------------
// A video's frame rate: 1 / the median interval between consecutive frames'
// `time`s (robust to dropped frames); 0 when it has fewer than two frames or
// its times do not increase.
double MeasureFps(const Sequence& seq);
// A dataset's: 1 / the median over its videos of each video's median frame
// interval; 0 when no video has a rate.
double MeasureFps(const Dataset& data);
// True when two known rates differ by more than 5% of the larger; false when
// either is 0 (unknown).
bool FpsDiffers(double a, double b);

// `seq` at `fps` frames per second: frames at t0 + k/fps (t0 the first
// frame's time, up to the last frame's time), index k. Each hand's joints
// are linearly interpolated in time between the two neighbouring original
// frames when both hold that hand (absent otherwise); world_R_cam is slerped
// when both neighbours have it (absent otherwise); the activity and extras
// are the nearer neighbour's. A new time that falls on an original frame
// (within 1e-6 of a period) copies that frame. Precondition: fps > 0 and
// strictly increasing times.
Sequence ResampleSequence(const Sequence& seq, double fps);

// Resamples every video of `data` whose rate differs from the dataset's
// (MeasureFps) by more than 5% to that rate; returns one note per such video
// ("video 'v3' runs at 15 frames/s: resampled to 30").
std::vector<std::string> ResampleToOneRate(Dataset* data);
// Whether every video's rate is within 5% of the dataset's (nothing to resample).
bool HasOneRate(const Dataset& data);

// The mapping back: rotations at the resampled frames' `resampled_times`
// (increasing) to each frame of `original`. Offline (causal false), frame t
// gets the slerp between the two resampled predictions around it (nullopt
// if either is missing); past the last resampled time, by less than the
// last interval, it keeps the last prediction. Causal, it gets the latest
// resampled prediction at or before t, which depends on no later frame.
std::vector<std::optional<Mat3>> MapToOriginalFrames(
    const Sequence& original, const std::vector<double>& resampled_times,
    const std::vector<std::optional<Mat3>>& resampled, bool causal = false);
// The same for a per-frame scalar (linear; NaN where either is NaN).
std::vector<double> MapToOriginalFrames(const Sequence& original,
                                        const std::vector<double>& resampled_times,
                                        const std::vector<double>& resampled, bool causal = false);

// ---- Splits ---------------------------------------------------------------
// A reference to one frame: sequence index and frame index within it.
struct FrameRef {
  int sequence = 0;
  int frame = 0;
};

// The paper's frame-level split: within each subject, a random `fraction` of
// the frames goes to validation (so windows of one video fall on both sides).
// Frames are the given candidates (e.g. frames with both wrists). Deterministic
// for a seed.
void FrameLevelSplit(const std::vector<FrameRef>& candidates, const Dataset& data, double fraction,
                     uint64_t seed, std::vector<FrameRef>* train, std::vector<FrameRef>* val);

// A video-level split: within each subject, a random `fraction` of the videos
// (rounded, at most all but one) goes to validation with all its candidate
// frames, so that validation measures videos the training never saw.
// Deterministic for a seed; each side keeps the candidates' order.
void VideoLevelSplit(const std::vector<FrameRef>& candidates, const Dataset& data, double fraction,
                     uint64_t seed, std::vector<FrameRef>* train, std::vector<FrameRef>* val);

// Subject-level k-fold: subjects are shuffled with the seed and dealt into k
// folds; returns, per fold, the sequence indices whose subject is held out.
// Sequences with an empty subject are treated as their own subject (video id).
std::vector<std::vector<int>> SubjectFolds(const Dataset& data, int k, uint64_t seed);

// Sets each video's subject to the block of contiguous video ids it falls in:
// the ids sorted (as strings) and dealt into `blocks` runs of near-equal size,
// named "block1".."blockN". For clips cut from longer recordings with
// sequential ids (HOT3D-Clips), neighbouring ids are likely one recording, so
// subject-level folds over blocks keep a recording on one side of a split.
void SubjectsFromIdBlocks(Dataset* data, int blocks);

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

}  // namespace wc
