// Train / validation splits and subject-level folds of a Dataset.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "wristcompass/sequence.h"

namespace wc {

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

}  // namespace wc
