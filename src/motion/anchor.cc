// AnchorVisualTrack: the visual increments fused with absolute rotations of
// some frames (FuseRotations, the anchors as its measurements), each frame's
// increment then taken from the smoothed rotations.
#include <set>

#include "wristcompass/motion.h"

namespace wc {
namespace {

bool Fail(const std::string& message, std::string* error) {
  *error = message;
  return false;
}

}  // namespace

bool AnchorOptions::IsValid(std::string* error) const {
  if (!(sigma_deg > 0 && sigma_deg < 90))
    return Fail("anchor: sigma must be in (0, 90) deg", error);
  if (!(visual_sigma_deg > 0 && visual_sigma_deg < 90))
    return Fail("anchor: the visual sigma must be in (0, 90) deg", error);
  if (!(gate_sigmas > 0)) return Fail("anchor: the gate must be > 0 sigmas", error);
  return true;
}

bool AnchorVisualTrack(const Sequence& anchors, const AnchorOptions& options, VisualTrack* track,
                       AnchorStats* stats, std::string* error) {
  *stats = AnchorStats();
  if (!options.IsValid(error)) return false;
  std::set<int64_t> anchored;
  for (const Frame& f : anchors.frames)
    if (f.world_R_cam) anchored.insert(f.index);
  FusionOptions fusion;
  fusion.hand_sigma_deg = options.sigma_deg;
  fusion.visual_sigma_deg = options.visual_sigma_deg;
  fusion.gate_sigmas = options.gate_sigmas;
  Sequence smoothed;
  FusionStats fused;
  if (!FuseRotations(anchors, {}, *track, fusion, &smoothed, &fused, error)) return false;
  stats->anchors = fused.hand_used + fused.hand_gated;
  stats->used = fused.hand_used;
  if (stats->used == 0) return true;
  int64_t first = -1, last = -1;
  for (const VisualStep& s : track->steps)
    if (anchored.count(s.index)) {
      if (first < 0) first = s.index;
      last = s.index;
    }
  for (size_t t = 1; t < track->steps.size(); ++t) {
    VisualStep& s = track->steps[t];
    const Mat3 prev_R_cam = ProjectToSO3(smoothed.frames[t - 1].world_R_cam->transpose() *
                                         *smoothed.frames[t].world_R_cam);
    if (!s.valid) {
      if (s.index <= first || s.index > last) continue;
      s.valid = true;
      s.confidence = VisualConfidence(GeodesicDistanceDeg(prev_R_cam, Mat3::Identity()), 0);
      ++stats->bridged;
    }
    s.prev_R_cam = prev_R_cam;
  }
  return true;
}

}  // namespace wc
