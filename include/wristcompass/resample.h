// Frame rates: a video's measured rate, resampling to one rate, and mapping
// predictions made at that rate back to the original frames.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "wristcompass/sequence.h"

namespace wc {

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

}  // namespace wc
