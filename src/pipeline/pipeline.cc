// RunVideo: one pass over the frames (the hands, the visual track, the
// keyframes to anchor it to), then, offline, the hand model's prediction, the
// anchoring and the fusion; causally, all of it frame by frame.
#include "wristcompass/pipeline.h"

#include <chrono>
#include <cmath>
#include <memory>

#include "label/keyframes.h"
#include "wristcompass/video.h"

namespace wc {
namespace {

bool Fail(const std::string& message, std::string* error) {
  *error = message;
  return false;
}

bool TracksHands(const RunOptions& o) {
  return o.mode != RunMode::kVisionOnly || o.visual.mask_hands;
}

VisualOptions VisualFor(const RunOptions& o) {
  VisualOptions visual = o.visual;
  if (visual.valid_radius_fraction == 0) UseLensLimit(o.extract, &visual);
  return visual;
}

// The frames alone (no hand tracker), as ExtractSequence gives them.
bool DecodeFrames(const std::string& input, const ExtractOptions& extract,
                  const ExtractProgress& progress, const FrameObserver& observer,
                  ExtractStats* stats, std::string* error) {
  const auto start = std::chrono::steady_clock::now();
  if (!extract.IsValid(error)) return false;
  auto reader = FrameReader::Open(input, extract.image_fps, error);
  if (!reader) return false;
  ImageView image;
  Frame frame;
  while (reader->Next(&image, &frame.index, &frame.time)) {
    Intrinsics k;
    if (!FrameIntrinsics(extract, image.width, image.height, &k, error) ||
        !observer(image, k, frame, {}, error))
      return Fail(input + ": frame " + std::to_string(frame.index) + ": " + *error, error);
    stats->intrinsics = k;
    ++stats->frames;
    stats->skipped = reader->skipped();
    stats->decode_ms = reader->decode_ms();
    stats->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (progress) progress(*stats, reader->info().frame_count);
  }
  if (stats->frames == 0) return Fail(input + ": no frame could be decoded", error);
  return true;
}

// Every frame of `input` through `observer`, with the hands found in it when
// the options track them (their frames kept in `hands` when not null).
bool Decode(const std::string& input, const RunOptions& o, const ExtractProgress& progress,
            const FrameObserver& observer, Sequence* hands, ExtractStats* stats,
            std::string* error) {
  *stats = ExtractStats();
  if (TracksHands(o))
    return ExtractSequence(input, o.extract, progress, observer, hands, stats, error);
  FrameObserver keep = observer;
  if (hands) {
    hands->video = VideoIdOf(input);
    keep = [&](const ImageView& image, const Intrinsics& k, const Frame& frame,
               const std::vector<HandObservation>& none, std::string* err) {
      hands->frames.push_back(frame);
      return observer(image, k, frame, none, err);
    };
  }
  return DecodeFrames(input, o.extract, progress, keep, stats, error);
}

// The LabelOptions of the anchoring's keyframes: the track's camera, hand
// tracker and masks, COLMAP run once, the registered keyframes alone.
LabelOptions AnchorLabelOptions(const std::string& input, const RunOptions& o) {
  const SfmAnchorOptions& sfm = *o.anchoring;
  LabelOptions label;
  label.video = o.extract;
  label.step = sfm.step;
  label.max_gap = 1;  // no slerp between keyframes
  label.max_runs = 1;
  label.min_registered = sfm.min_registered;
  label.mask_top = o.visual.mask_top;
  label.mask_bottom = o.visual.mask_bottom;
  label.mask_hands = TracksHands(o) && o.visual.mask_hands;
  label.colmap = sfm.colmap;
  label.features = sfm.features;
  if (!sfm.workdir.empty()) label.workdir = sfm.workdir + "/" + VideoIdOf(input);
  return label;
}

// COLMAP on the keyframes, and the track held to the registered ones. Too few
// registered leaves the track as it is, with the reason in the stats.
bool Anchor(const std::string& input, const SfmAnchorOptions& sfm, label::KeyframeSet* keyframes,
            const LabelProgress& progress, VisualTrack* track, RunStats* stats,
            std::string* error) {
  Sequence registered;
  if (!keyframes->Reconstruct(progress, &registered, &stats->sfm, error)) {
    const bool too_few =
        stats->sfm.colmap_seconds > 0 && stats->sfm.registered_fraction() < sfm.min_registered;
    if (!too_few) return false;
    stats->unanchored_why = *error;
    error->clear();
    return true;
  }
  if (!AnchorVisualTrack(registered, sfm.anchor, track, &stats->anchor, error))
    return Fail(input + ": " + *error, error);
  return true;
}

// A frame of the output: its index, time and rotation, nothing else.
Frame RotationFrame(const Frame& f) {
  Frame out;
  out.index = f.index;
  out.time = f.time;
  out.world_R_cam = f.world_R_cam;
  return out;
}

bool Emit(const Frame& f, const RunCallbacks& callbacks, RunResult* result, std::string* error) {
  ++result->stats.frames;
  result->stats.with_rotation += f.world_R_cam.has_value();
  if (callbacks.rotation) return callbacks.rotation(RotationFrame(f), error);
  result->rotations.frames.push_back(RotationFrame(f));
  return true;
}

// The model's rotations of one video's hands, and each frame's ensemble
// spread (empty for a single model).
Sequence PredictVideo(const Model& model, const Sequence& hands, std::vector<double>* spread) {
  Dataset data;
  data.sequences.push_back(hands);
  spread->clear();
  Dataset pred = PredictDataset(model, data, model.ensemble_size() > 1 ? spread : nullptr);
  return std::move(pred.sequences[0]);
}

bool RunOffline(const std::string& input, const Model* model, const RunOptions& o,
                const RunCallbacks& callbacks, RunResult* result, std::string* error) {
  std::unique_ptr<VisualRotation> rotation;
  if (o.mode != RunMode::kHandsOnly && !(rotation = VisualRotation::Create(VisualFor(o), error)))
    return false;
  std::unique_ptr<label::KeyframeSet> keyframes;
  if (o.anchoring &&
      !(keyframes = label::KeyframeSet::Create(input, AnchorLabelOptions(input, o), error)))
    return false;
  VisualTrack& track = result->visual;
  FrameObserver observer = [&](const ImageView& image, const Intrinsics& k, const Frame& frame,
                               const std::vector<HandObservation>& hands, std::string* err) {
    if (rotation) {
      track.steps.emplace_back();
      if (!rotation->Process(image, k, hands, frame.index, frame.time, &track.steps.back(), err))
        return false;
    }
    return !keyframes || keyframes->Add(image, k, frame.index, frame.time, hands, err);
  };
  RunStats& stats = result->stats;
  Sequence* hands = o.mode != RunMode::kVisionOnly || o.keep_hands ? &result->hands : nullptr;
  if (!Decode(input, o, callbacks.decoding, observer, hands, &stats.extract, error)) return false;
  if (rotation) {
    rotation->Refine(&track.steps);
    stats.odometry = rotation->stats();
  }
  if (keyframes &&
      !Anchor(input, *o.anchoring, keyframes.get(), callbacks.sfm, &track, &stats, error))
    return false;
  keyframes.reset();  // its temporary folder goes
  Sequence rotations;
  if (o.mode == RunMode::kVisionOnly) {
    rotations = ChainVisualTrack(track);
  } else {
    std::vector<double> spread;
    rotations = PredictVideo(*model, result->hands, &spread);
    FusionOptions fusion = o.fusion;
    fusion.causal = false;
    Sequence fused;
    if (o.mode == RunMode::kFused) {
      if (!FuseRotations(rotations, spread, track, fusion, &fused, &stats.fusion, error))
        return Fail(input + ": " + *error, error);
      rotations = std::move(fused);
    }
  }
  for (const Frame& f : rotations.frames)
    if (!Emit(f, callbacks, result, error)) return false;
  return true;
}

// One frame's rotation, causally: the hand model's (online), then the fusion
// with the visual step, or the visual increments chained alone.
class CausalRunner {
 public:
  bool Init(const Model* model, const RunOptions& o, std::string* error) {
    o_ = &o;
    model_ = model;
    PredictOptions predict;
    predict.causal = true;
    if (o.mode != RunMode::kVisionOnly && !(online_ = OnlinePredictor::Create(*model, predict, error)))
      return false;
    if (o.mode != RunMode::kHandsOnly && !(rotation_ = VisualRotation::Create(VisualFor(o), error)))
      return false;
    FusionOptions fusion = o.fusion;
    fusion.causal = true;
    return o.mode != RunMode::kFused || (fusion_ = CausalFusion::Create(fusion, error));
  }

  bool Step(const ImageView& image, const Intrinsics& k, const Frame& frame,
            const std::vector<HandObservation>& hands, RunResult* result, Frame* out,
            std::string* error) {
    *out = RotationFrame(frame);
    double spread = NAN;
    if (online_) {
      out->world_R_cam = online_->Push(frame, &spread);
      if (!online_->error().empty()) return Fail(online_->error(), error);
      if (model_->ensemble_size() == 1) spread = NAN;
    }
    if (!rotation_) return true;
    VisualStep step;
    if (!rotation_->Process(image, k, hands, frame.index, frame.time, &step, error)) return false;
    if (o_->keep_visual) result->visual.steps.push_back(step);
    if (fusion_) {
      Mat3 fused;
      if (!fusion_->Push(step, out->world_R_cam, spread, &fused, error)) return false;
      out->world_R_cam = fused;
      return true;
    }
    if (step.valid && !first_) chained_ = ProjectToSO3(chained_ * step.prev_R_cam);
    first_ = false;
    out->world_R_cam = chained_;
    return true;
  }

  FusionStats fusion_stats() const { return fusion_ ? fusion_->stats() : FusionStats(); }
  OdometryStats odometry_stats() const { return rotation_ ? rotation_->stats() : OdometryStats(); }

 private:
  const RunOptions* o_ = nullptr;
  const Model* model_ = nullptr;
  std::unique_ptr<OnlinePredictor> online_;
  std::unique_ptr<VisualRotation> rotation_;
  std::unique_ptr<CausalFusion> fusion_;
  Mat3 chained_ = Mat3::Identity();
  bool first_ = true;
};

bool RunCausal(const std::string& input, const Model* model, const RunOptions& o,
               const RunCallbacks& callbacks, RunResult* result, std::string* error) {
  CausalRunner runner;
  if (!runner.Init(model, o, error)) return false;
  FrameObserver observer = [&](const ImageView& image, const Intrinsics& k, const Frame& frame,
                               const std::vector<HandObservation>& hands, std::string* err) {
    Frame out;
    if (!runner.Step(image, k, frame, hands, result, &out, err)) return false;
    if (o.keep_hands) result->hands.frames.push_back(frame);
    return Emit(out, callbacks, result, err);
  };
  result->hands.video = result->video;
  if (!Decode(input, o, callbacks.decoding, observer, nullptr, &result->stats.extract, error))
    return false;
  result->stats.fusion = runner.fusion_stats();
  result->stats.odometry = runner.odometry_stats();
  return true;
}

}  // namespace

bool SfmAnchorOptions::IsValid(std::string* error) const {
  if (step < 1) return Fail("anchoring: step must be at least 1", error);
  if (!(min_registered > 0 && min_registered <= 1))
    return Fail("anchoring: min_registered (the share of keyframes) must be in (0, 1]", error);
  if (colmap.empty()) return Fail("anchoring: colmap (the executable) is empty", error);
  if (!anchor.IsValid(error)) return Fail("anchoring: " + *error, error);
  return true;
}

const char* RunModeName(RunMode mode) {
  switch (mode) {
    case RunMode::kHandsOnly:
      return "hands-only";
    case RunMode::kVisionOnly:
      return "vision-only";
    default:
      return "fused";
  }
}

bool RunOptions::IsValid(std::string* error) const {
  if (!extract.IsValid(error)) return false;
  if (mode != RunMode::kHandsOnly && !visual.IsValid(error)) return false;
  if (mode == RunMode::kFused && !fusion.IsValid(error)) return false;
  if (mode == RunMode::kFused && !visual.mask_hands)
    return Fail("visual.mask_hands false applies to the vision-only mode (the fused mode tracks "
                "the hands for the model)",
                error);
  if (!anchoring) return true;
  if (causal) return Fail("anchoring needs the whole video: not with causal", error);
  if (mode == RunMode::kHandsOnly)
    return Fail("anchoring holds the visual track: not with the hands-only mode", error);
  return anchoring->IsValid(error);
}

bool RunVideo(const std::string& input, const Model* model, const RunOptions& options,
              const RunCallbacks& callbacks, RunResult* result, std::string* error) {
  *result = RunResult();
  if (!options.IsValid(error)) return false;
  if (options.mode != RunMode::kVisionOnly && (!model || model->empty()))
    return Fail(std::string("the ") + RunModeName(options.mode) + " mode needs a hand model",
                error);
  result->video = VideoIdOf(input);
  result->rotations.video = result->video;
  result->visual.video = result->video;
  const bool ok = options.causal ? RunCausal(input, model, options, callbacks, result, error)
                                 : RunOffline(input, model, options, callbacks, result, error);
  if (!ok) return false;
  if (!options.keep_hands) result->hands = Sequence();
  if (!options.keep_visual || options.mode == RunMode::kHandsOnly) result->visual = VisualTrack();
  return true;
}

}  // namespace wc
