// The keyframe visual odometry behind VisualOptions::Tracker::kOdometry
// (keyframe_odometry.cc says how it works). Internal to libwristcompass.
#pragma once

#include <memory>

#include "wristcompass/motion.h"

namespace wc::motion {

// Precondition: options.IsValid().
std::unique_ptr<VisualRotation> CreateKeyframeOdometry(const VisualOptions& options);

}  // namespace wc::motion
