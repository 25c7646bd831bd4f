// The video front end: RGB frames -> both hands' 21 joints in the camera frame,
// on MediaPipe Hands' models (palm detection, hand landmarks) run by XNNPACK.
// One header per concern, all included here:
//   camera.h        images, intrinsics, lens distortion, calibration files
//   camera_table.h  one pinhole camera per video (--cameras)
//   hand_tracker.h  the tracker and the 3D lifting of a hand
//   video.h         frames in (FrameReader), the overlay out (OverlayWriter)
//   extract.h       a video to a Sequence (ExtractSequence)
#pragma once

#include "wristcompass/camera.h"
#include "wristcompass/camera_table.h"
#include "wristcompass/extract.h"
#include "wristcompass/hand_tracker.h"
#include "wristcompass/video.h"
