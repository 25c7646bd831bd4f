// The options of the visual rotation and of the fusion, shared by `visual`,
// `extract --visual-out`, `fuse`, `predict --visual` and `run`, and the
// anchoring to structure-from-motion of `visual` and `run`.
#pragma once

#include <CLI/CLI.hpp>
#include <mutex>
#include <string>

#include <optional>

#include "wristcompass/pipeline.h"

namespace wc::cli {

struct VisualCliOptions {
  VisualOptions visual;
  std::string tracker;          // empty: VisualOptions' own
  std::string solver;           // empty: VisualOptions' own (select)
  std::string hide_background;  // blank|blur:FROM-TO, empty: none
  bool no_hand_mask = false;
  bool no_shift_recovery = false;
  CLI::Option* select_max_turn = nullptr;  // given only with --solver select
  std::vector<CLI::Option*> two_view_only, odometry_only;  // refused with the other tracker
};
// `with_hand_mask_flag`: whether the command offers --no-hand-mask (a command
// that tracks the hands anyway always masks them).
// Returns the options added, for OnlyWith().
std::vector<CLI::Option*> AddVisualOptions(CLI::App* app, bool with_hand_mask_flag,
                                           VisualCliOptions* o);
// Fills `out` (the lens limit from `video`); false with the option at fault.
bool ToVisualOptions(const VisualCliOptions& o, const ExtractOptions& video, VisualOptions* out,
                     std::string* error);

std::vector<CLI::Option*> AddFusionOptions(CLI::App* app, FusionOptions* o);

// --sfm-step and the options that need it.
struct SfmCliOptions {
  int step = 0;  // 0: no anchoring; else SfmAnchorOptions::step
  SfmAnchorOptions sfm;
  std::string features = SfmFeaturesName(SfmAnchorOptions().features);
  std::vector<CLI::Option*> needs_step;
};
void AddSfmOptions(CLI::App* app, SfmCliOptions* o);
// The anchoring of RunOptions: none without --sfm-step; false naming the
// option at fault.
bool ToSfmAnchorOptions(const SfmCliOptions& o, std::optional<SfmAnchorOptions>* out,
                        std::string* error);
// COLMAP's stages on stderr as "<command>: <video>: COLMAP <stage> (N
// frames)", `print` held while writing; nothing when `quiet`.
LabelProgress SfmProgress(const std::string& command, const std::string& video, bool quiet,
                          std::mutex* print);
// "; anchored to K of N keyframes (...)" or "; not anchored: WHY" for a
// video's summary line; empty without anchoring.
std::string AnchoringSummary(const RunOptions& options, const RunStats& stats);

// False naming the first of `options` that was given when `enabled` is false,
// then `reason` ("--inlier-deg needs --visual-out"): an option that cannot
// apply is refused.
bool OnlyWith(bool enabled, const std::vector<CLI::Option*>& options, const std::string& reason,
              std::string* error);

}  // namespace wc::cli
