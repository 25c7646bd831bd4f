// Internal to the library and its front ends (the `visual` command, the
// Python module, the tests): the visual track of a whole video in one call.
#pragma once

#include <string>

#include "wristcompass/motion.h"

namespace wc {

// The visual track of a whole video (frames decoded here; hands tracked with
// video.tracker when options.mask_hands). `extract --visual-out` computes the
// same in its own pass over the frames.
bool TrackVisualRotation(const std::string& input, const ExtractOptions& video,
                         const VisualOptions& options, VisualTrack* out, std::string* error);

}  // namespace wc
