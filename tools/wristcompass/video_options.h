// The options `extract` and `run` share (camera, hand models, threads), their
// checks, and the progress line both print while frames go through.
#pragma once

#include <CLI/CLI.hpp>
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "wristcompass/vision.h"

namespace wc::cli {

// Threads for the hand models when --threads is not given: one per tracked
// hand, min(2, cores).
int DefaultThreads();

struct VideoOptions {
  std::vector<std::string> inputs;
  std::string intrinsics, distortion, camera, hand_model = kDefaultHandModel, models_dir, int8_ranges;
  std::string cameras;                   // a camera table: each input's camera is its row
  std::vector<CLI::Option*> one_camera;  // --intrinsics, --camera, --fov: not with --cameras
  double fov = kDefaultHorizontalFovDeg, fps = 30.0;
  int threads = DefaultThreads();  // min(2, cores): two hands at once
  int palm_every = 1;
  std::optional<int> int8_float_ops, int8_float_tail;  // unset: the hand model's own
  bool no_tracking = false, mirrored = false, quiet = false;
};

// Adds the positional input(s) (one, or several when `many`) and the shared
// options; the hand models are --hand-model everywhere (--model is always a
// rotation model).
void AddVideoOptions(CLI::App* app, bool many, VideoOptions* o);

// Checks the values and fills `out`; false with a message naming the option.
bool ToExtractOptions(const VideoOptions& o, ExtractOptions* out, std::string* error);

// The options of each input: `base` for every one, or with --cameras `base`
// with the input's row of the table (CameraTableOptions: every input looked
// up before any work, then, with `check_sizes`, each one's frame size checked
// by decoding its first frame). where[i] is "<table>:<line>" of inputs[i]'s
// row, empty without --cameras.
bool OptionsPerInput(const VideoOptions& o, const ExtractOptions& base, bool check_sizes,
                     std::vector<ExtractOptions>* out, std::vector<std::string>* where,
                     std::string* error);

// False naming two inputs that give one video id (VideoIdOf), checked before
// any work so that one output CSV has one video per input.
bool CheckUniqueVideoIds(const std::vector<std::string>& inputs, std::string* error);

// "<cmd>: frame N/TOTAL (P%), F fps": every half second on a terminal
// (rewritten in place), every ten seconds otherwise; nothing when quiet.
// Prints each of the tracker's notes ("<cmd>: note: ...") once per process,
// whichever video or thread gives it first; even with -q.
void PrintNotes(const std::string& cmd, const ExtractStats& stats);

class VideoProgress {
 public:
  VideoProgress(std::string cmd, bool quiet);
  void Update(const ExtractStats& s, int64_t total);
  void Done();  // ends a line left open on a terminal

 private:
  std::string cmd_;
  bool quiet_, tty_, dirty_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace wc::cli
