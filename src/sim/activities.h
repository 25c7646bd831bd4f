// The named activity primitives (cyclic, discrete, decoupled) and the
// composition of a video's motion plan from episodes of one activity, with
// decoupling glances and, in kitchens, whole-body turns between work places.
#pragma once

#include <string>
#include <vector>

#include "sim/script.h"

namespace wc::sim {

enum class ActivityKind { kCyclic, kDiscrete, kDecoupled };
const char* ActivityKindName(ActivityKind kind);  // "cyclic", "discrete", "decoupled"

struct ActivityInfo {
  const char* name;
  ActivityKind kind;
};
// Every primitive, in a fixed order.
const std::vector<ActivityInfo>& ActivityTable();
// Null for an unknown name.
const ActivityInfo* FindActivity(const std::string& name);

struct ComposeOptions {
  double duration = 3.0;             // seconds
  double body_turns_per_minute = 0;  // whole-body turns to another work place
  double body_turn_deg = 0;          // typical turn angle
  double glance_scale = 1.0;         // multiplies the subject's glance rate
};

// The plan of one video of `activity` (must be a known name).
Script ComposeScript(const ActivityInfo& activity, const Subject& subject, const Scene& scene,
                     const ComposeOptions& options, Rng* rng);

}  // namespace wc::sim
