// The image region a tracked hand covers: its landmarks' hull and its forearm,
// filled and dilated. Background-only methods (structure-from-motion labels,
// visual rotation) mask it out. Internal to libwristcompass.
#pragma once

#include <opencv2/core.hpp>

#include "wristcompass/vision.h"

namespace wc {

// Zeroes in `mask` (CV_8U) the hand's landmarks and its forearm (from the wrist
// away from the middle finger's knuckle, three hand lengths), dilated by about
// a third of the hand's size. `scale` maps the landmarks' pixels to the
// mask's (e.g. 0.5 for a mask of half the frame's size).
void MaskHand(const HandObservation& hand, double scale, cv::Mat* mask);

}  // namespace wc
