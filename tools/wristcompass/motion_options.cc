#include "motion_options.h"

#include <cstdio>


namespace wc::cli {

std::vector<CLI::Option*> AddVisualOptions(CLI::App* app, bool with_hand_mask_flag,
                                           VisualCliOptions* o) {
  VisualOptions& v = o->visual;
  std::vector<CLI::Option*> added = {
      app->add_option("--tracker", o->tracker,
                      "how the background is tracked: two-view (each frame's rotation from its "
                      "keyframe's corners alone) or odometry (a keyframe visual odometry: "
                      "landmarks, each frame's pose fitted to them, a local bundle adjustment)")
          ->default_str(VisualTrackerName(v.tracker)),
      app->add_option("--solver", o->solver,
                      "with --tracker two-view: the two-view model: select (the default: per frame, the essential "
                      "matrix where fewer than half the corners fit the rotation alone, the turn "
                      "is slower than --select-max-turn and its GRIC is lower: a wearer who walks "
                      "or leans over near counters), rotation (2-point RANSAC on bearings), or "
                      "essential (five-point, OpenCV)"),
      o->select_max_turn =
          app->add_option(
                 "--select-max-turn", v.select_max_turn_deg_s,
                 "with --tracker two-view --solver select: no essential matrix on a frame that turns faster "
                 "than this, degrees per second (fast turns blur the corners; 0: no limit)")
              ->capture_default_str(),
      app->add_option("--visual-width", v.process_width,
                      "visual tracking on frames shrunk to this width")
          ->capture_default_str(),
      app->add_option("--visual-features", v.max_features, "corners per visual keyframe")
          ->capture_default_str(),
      app->add_option("--inlier-deg", v.inlier_threshold_deg, "visual RANSAC inlier angle, degrees")
          ->capture_default_str(),
      app->add_option("--min-inliers", v.min_inliers, "fewer visual inliers: the frame is blind")
          ->capture_default_str(),
      app->add_option("--retry-inlier-deg", v.retry_threshold_deg,
                      "with --tracker two-view: a visual fit that fails at --inlier-deg is tried "
                      "once at this angle (fast turns; 0: never)")
          ->capture_default_str(),
      app->add_option("--bridge-s", v.bridge_seconds,
                      "a blind frame keeps the last frame with a rotation, and frames up to this "
                      "many seconds after it are matched against it (0: start again at once)")
          ->capture_default_str(),
      app->add_flag("--no-shift-recovery", o->no_shift_recovery,
                    "with --tracker two-view: a failed visual frame is not tracked again from "
                    "the whole view's shift"),
      app->add_option("--visual-mask-top", v.mask_top,
                      "pixel rows at the top kept out of the corners"),
      app->add_option("--visual-mask-bottom", v.mask_bottom, "pixel rows at the bottom kept out"),
      app->add_option("--hide-background", o->hide_background,
                      "blank:FROM-TO or blur:FROM-TO, a stress test of vision: on these frames "
                      "the view outside the tracked hands is blanked (the hands and the held "
                      "object fill it) or blurred before the visual rotation; the hands are "
                      "tracked on the frames as they are"),
  };
  o->odometry_only = {
      app->add_option("--odometry-window", v.odometry_window,
                      "with --tracker odometry: keyframes in the local bundle adjustment")
          ->capture_default_str(),
      app->add_option("--odometry-parallax", v.odometry_parallax_deg,
                      "with --tracker odometry: a new keyframe when the median parallax since "
                      "the last one, its rotation taken out, passes this many degrees")
          ->capture_default_str(),
      app->add_option("--odometry-inlier-px", v.odometry_inlier_px,
                      "with --tracker odometry: a landmark's reprojection bound, processing "
                      "pixels")
          ->capture_default_str(),
  };
  added.insert(added.end(), o->odometry_only.begin(), o->odometry_only.end());
  for (const char* name :
       {"--solver", "--select-max-turn", "--retry-inlier-deg", "--no-shift-recovery"})
    o->two_view_only.push_back(app->get_option(name));
  if (with_hand_mask_flag)
    added.push_back(app->add_flag(
        "--no-hand-mask", o->no_hand_mask,
        "do not track and mask the hands (faster; the hands are then RANSAC outliers)"));
  for (CLI::Option* option : added) option->group("Vision (the background's rotation)");
  return added;
}

bool ToVisualOptions(const VisualCliOptions& o, const ExtractOptions& video, VisualOptions* out,
                     std::string* error) {
  *out = o.visual;
  if (!o.tracker.empty() && !ParseVisualTracker(o.tracker, &out->tracker, error)) {
    *error = "--tracker: " + *error;
    return false;
  }
  const bool odometry = out->tracker == VisualTracker::kOdometry;
  for (const CLI::Option* option : odometry ? o.two_view_only : o.odometry_only)
    if (option->count() > 0) {
      *error = option->get_name() + " applies with --tracker " +
               (odometry ? "two-view" : "odometry") + " only";
      return false;
    }
  if (!o.solver.empty() && !ParseRotationSolver(o.solver, &out->solver, error)) {
    *error = "--solver: " + *error;
    return false;
  }
  if (o.select_max_turn && o.select_max_turn->count() > 0 &&
      out->solver != RotationSolver::kSelect) {
    *error = "--select-max-turn applies with --solver select only";
    return false;
  }
  if (!o.hide_background.empty() && !ParseHideBackground(o.hide_background, out, error)) {
    *error = "--hide-background: " + *error;
    return false;
  }
  out->mask_hands = !o.no_hand_mask;
  out->recover_by_shift = !o.no_shift_recovery;
  UseLensLimit(video, out);
  return out->IsValid(error);
}

std::vector<CLI::Option*> AddFusionOptions(CLI::App* app, FusionOptions* o) {
  std::vector<CLI::Option*> added = {
      app->add_option("--hand-sigma", o->hand_sigma_deg,
                      "fusion: the hand model's orientation noise per frame, degrees "
                      "(default: 20, with --causal 40)"),
      app->add_option("--visual-sigma", o->visual_sigma_deg,
                      "fusion: noise of a still, all-inlier visual increment, degrees (any other: "
                      "over its confidence)")
          ->capture_default_str(),
      app->add_option("--blind-sigma", o->blind_sigma_deg,
                      "fusion: process noise of a frame where vision is blind, degrees")
          ->capture_default_str(),
      app->add_option("--gate", o->gate_sigmas,
                      "fusion: hand measurements this many sigmas off the prediction are dropped")
          ->capture_default_str(),
  };
  for (CLI::Option* option : added) option->group("Fusion of hands and vision");
  return added;
}

void AddSfmOptions(CLI::App* app, SfmCliOptions* o) {
  app->add_option("--sfm-step", o->step,
                  "anchor the visual track to structure-from-motion: COLMAP on every N-th frame "
                  "(hands masked), its registered keyframes fused with the track; slow "
                  "(docs/results-real.md); 0: none")
      ->capture_default_str();
  o->needs_step = {
      app->add_option("--sfm-sigma", o->sfm.anchor.sigma_deg,
                      "with --sfm-step: a COLMAP keyframe's rotation error, degrees")
          ->capture_default_str(),
      app->add_option("--colmap", o->sfm.colmap, "with --sfm-step: the COLMAP executable")
          ->capture_default_str(),
      app->add_option("--sfm-features", o->features,
                      "with --sfm-step: the keyframes' features and matches, colmap or opencv "
                      "(label --features)")
          ->capture_default_str(),
      app->add_option("--sfm-workdir", o->sfm.workdir,
                      "with --sfm-step: keep COLMAP's work (frames, masks, database, models, log) "
                      "in DIR/<video>")};
  for (CLI::Option* option : o->needs_step) option->group("Anchoring (with --sfm-step)");
}

bool ToSfmAnchorOptions(const SfmCliOptions& o, std::optional<SfmAnchorOptions>* out,
                        std::string* error) {
  out->reset();
  if (o.step < 0) {
    *error = "--sfm-step must be >= 0 (0: no anchoring)";
    return false;
  }
  if (!OnlyWith(o.step > 0, o.needs_step, "needs --sfm-step", error)) return false;
  SfmAnchorOptions sfm = o.sfm;
  if (!ParseSfmFeatures(o.features, &sfm.features, error)) {
    *error = "--sfm-features: " + *error;
    return false;
  }
  if (o.step == 0) return true;
  sfm.step = o.step;
  if (!sfm.IsValid(error)) return false;
  *out = sfm;
  return true;
}

LabelProgress SfmProgress(const std::string& command, const std::string& video, bool quiet,
                          std::mutex* print) {
  if (quiet) return nullptr;
  return [print, command, video](const std::string& stage, int64_t frames) {
    if (stage == "decoding") return;
    std::lock_guard<std::mutex> lock(*print);
    std::fprintf(stderr, "%s: %s: COLMAP %s (%lld frames)\n", command.c_str(), video.c_str(),
                 stage.c_str(), static_cast<long long>(frames));
  };
}

std::string AnchoringSummary(const RunOptions& options, const RunStats& stats) {
  if (!options.anchoring) return "";
  if (!stats.unanchored_why.empty()) return "; not anchored: " + stats.unanchored_why;
  char line[240];
  std::snprintf(line, sizeof(line),
                "; anchored to %lld of %lld keyframes (COLMAP registered %lld in %.0f s), %lld "
                "blind frames bridged",
                static_cast<long long>(stats.anchor.used),
                static_cast<long long>(stats.sfm.keyframes),
                static_cast<long long>(stats.sfm.registered), stats.sfm.colmap_seconds,
                static_cast<long long>(stats.anchor.bridged));
  return line;
}

bool OnlyWith(bool enabled, const std::vector<CLI::Option*>& options, const std::string& reason,
              std::string* error) {
  if (enabled) return true;
  for (const CLI::Option* option : options)
    if (option->count() > 0) {
      *error = option->get_name() + " " + reason;
      return false;
    }
  return true;
}

}  // namespace wc::cli
