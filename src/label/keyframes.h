// Keyframes for structure-from-motion, written as a video's frames stream by,
// then COLMAP's reconstruction of them: LabelVideo decodes the frames itself,
// the pipeline (RunVideo) feeds them from its one pass over the video.
// Internal to the library.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "wristcompass/label.h"

namespace wc::label {

class KeyframeSet {
 public:
  // The keyframes of `input` go to options.workdir (its images/ and masks/
  // emptied first) or to a temporary folder removed with the set. Null with
  // the reason when the options are not valid or no folder can be made.
  static std::unique_ptr<KeyframeSet> Create(const std::string& input, const LabelOptions& options,
                                             std::string* error);
  ~KeyframeSet();
  // The next decoded frame (indices increasing), its intrinsics, and the
  // hands found in it (masked out, dilated, when options.mask_hands). Every
  // options.step-th frame is written with its mask. The error does not name
  // the frame: the caller that decodes it does.
  bool Add(const ImageView& view, const Intrinsics& intrinsics, int64_t index, double time,
           const std::vector<HandObservation>& hands, std::string* error);
  // COLMAP on the keyframes written so far (as LabelVideo: the largest model,
  // slerp across short gaps). `stats` is filled as far as it got.
  bool Reconstruct(const LabelProgress& progress, Sequence* out, LabelStats* stats,
                   std::string* error);
  int64_t frames() const;

 private:
  KeyframeSet();
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace wc::label
