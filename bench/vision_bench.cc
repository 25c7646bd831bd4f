// wristcompass-vision-bench: milliseconds per frame of each stage of the hand
// front end (decode, palm, landmark, PnP, GRU batch and online, the visual
// rotation) on one and two threads, and the end-to-end frames per second with
// tracking (and with the visual rotation in the same pass, as `run` does),
// on a 1080p video; then side by side: hand-tracking modes and models, palm
// detection policies, and the visual trackers (two-view with each solver, the
// keyframe odometry).
// The first line names the CPU and its vector extensions.
//
// Usage: wristcompass-vision-bench [VIDEO] [--model full|lite|int8] [--repeats N]
//                                  [--palm-every K] [--avx2-kernels]
//                                  [--int8-float-ops K] [--int8-float-tail T]
// --model int8 is `run`'s --hand-model int8 (its default: the shipped ranges,
// kInt8FloatOps and kInt8FloatTail unless --int8-float-ops and
// --int8-float-tail say otherwise), in every stage and pass; without --model
// the bench runs full, the float32 reference.
// --avx2-kernels makes XNNPACK keep to its AVX2 kernels on an AVX-512 CPU (for
// what AVX2-only CPUs get; ATEN_CPU_CAPABILITY=avx2 and OPENBLAS_CORETYPE=Haswell
// limit libtorch and OpenBLAS, Debian's OpenCV stops at AVX2; the CPU line says so).
// Without VIDEO it uses <cache>/bench/hands_1080p.mp4, made once with ffmpeg
// from the two cached test photographs (10 s, 30 fps, panning crops, a cut).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>

#include "bench_cpu.h"
#include "vision/executor.h"
#include "vision/hand_landmarker.h"
#include "vision/int8.h"
#include "wristcompass/internal/model_files.h"
#include "vision/palm_detector.h"
#include "wristcompass/eval.h"
#include "wristcompass/model.h"
#include "wristcompass/motion.h"
#include "wristcompass/simulate.h"
#include "wristcompass/vision.h"

namespace {

using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}
// CPU time in ms of this thread or of the whole process: unlike the wall
// clock, it does not grow when other programs share the cores.
double CpuMs(clockid_t clock) {
  timespec ts;
  clock_gettime(clock, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

bool MakeVideo(const std::string& path) {
  const std::string a = wc::vision::TestImagePath("2009_004587.jpg");
  const std::string b = wc::vision::TestImagePath("messi5.jpg");
  if (!std::ifstream(a) || !std::ifstream(b)) {
    std::fprintf(stderr, "vision-bench: photos missing: run scripts/fetch_test_images\n");
    return false;
  }
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  const std::string cmd =
      "ffmpeg -loglevel error -y -loop 1 -t 5 -framerate 30 -i '" + a +
      "' -loop 1 -t 5 -framerate 30 -i '" + b +
      "' -filter_complex \"[0:v]scale=1440:1800,pad=2200:1800:380:0,"
      "crop=1920:1080:x='140+140*sin(t*1.3)':y='650+50*sin(t*2.1)',setsar=1[a];"
      "[1:v]scale=2160:1348,crop=1920:1080:x='120+100*sin(t)':y='134+60*sin(t*1.7)',"
      "setsar=1[b];[a][b]concat=n=2:v=1[v]\" -map \"[v]\" -c:v libx264 -preset veryfast "
      "-crf 20 -pix_fmt yuv420p '" +
      path + "'";
  std::fprintf(stderr, "vision-bench: making %s with ffmpeg\n", path.c_str());
  return std::system(cmd.c_str()) == 0;
}

struct Row {
  double decode = 0, palm = 0, landmark = 0, pnp = 0, gru = 0, gru_online = 0, fps = 0, fps_gru = 0,
         visual = 0, cpu_visual = 0, fps_visual = 0;
  double hands_per_frame = 0, palm_frames = 0;
  // CPU ms per frame: the tracking thread, and the whole process (decoding
  // threads and XNNPACK workers included).
  double cpu_main = 0, cpu_process = 0, cpu_palm = 0, cpu_landmark = 0;
};

// Trackers side by side in one loop on the two-people photo: frames rotate
// between them, so load on the machine hits all alike. Prints the median
// wall ms per frame of each, its speed against modes[base], and on how many
// frames it has both hands.
bool TwoTrackedHands(const cv::Mat& photo,
                     const std::vector<std::pair<std::string, wc::HandTrackerOptions>>& modes,
                     size_t base, int repeats, std::string* error) {
  if (photo.empty()) return (*error = "photos missing: run scripts/fetch_test_images", false);
  const size_t n = modes.size();
  std::vector<std::unique_ptr<wc::HandTracker>> trackers(n);
  for (size_t m = 0; m < n; ++m)
    if (!(trackers[m] = wc::HandTracker::Create(modes[m].second, error))) return false;
  const wc::ImageView view{photo.data, photo.cols, photo.rows, photo.step[0]};
  const wc::Intrinsics k = wc::IntrinsicsFromFov(60, photo.cols, photo.rows);
  std::vector<std::vector<double>> ms(n);
  std::vector<int> both(n, 0);
  wc::Frame frame;
  for (int i = 0; i < 3 + 10 * repeats; ++i)
    for (size_t m = 0; m < n; ++m) {
      const auto t0 = Clock::now();
      if (!trackers[m]->Process(view, k, &frame, error)) return false;
      if (i < 3) continue;  // palm detection, then tracking settles
      ms[m].push_back(MsSince(t0));
      both[m] += frame.right.present && frame.left.present;
    }
  std::printf("\ntwo tracked hands (2009_004587.jpg), %zu rotating frames per mode:\n",
              ms[0].size());
  for (size_t m = 0; m < n; ++m)
    std::printf("%-44s %7.2f ms/frame  x%.2f  (both hands on %d)\n", modes[m].first.c_str(),
                wc::Median(ms[m]), wc::Median(ms[base]) / wc::Median(ms[m]), both[m]);
  return true;
}

// See main(): the palm_every policy against MediaPipe's rule, frames
// alternating between the two trackers.
bool PalmPolicy(const std::string& video, const wc::HandTrackerOptions& hand_model,
                int palm_every, std::string* error) {
  std::unique_ptr<wc::HandTracker> trackers[2];
  for (int m = 0; m < 2; ++m) {
    wc::HandTrackerOptions options = hand_model;
    options.threads = 2;
    options.palm_every = m == 0 ? 1 : palm_every;
    trackers[m] = wc::HandTracker::Create(options, error);
    if (!trackers[m]) return false;
  }
  cv::VideoCapture cap(video, cv::CAP_FFMPEG);
  cv::Mat image;
  double total_ms[2] = {0, 0};
  int palm_calls[2] = {0, 0}, hands[2] = {0, 0}, fewer = 0, frames = 0;
  wc::Frame frame[2];
  while (cap.read(image)) {
    const wc::ImageView view{image.data, image.cols, image.rows, image.step[0]};
    const wc::Intrinsics k = wc::IntrinsicsFromFov(90, image.cols, image.rows);
    for (int m = 0; m < 2; ++m) {
      const auto t0 = Clock::now();
      if (!trackers[m]->Process(view, k, &frame[m], error)) return false;
      total_ms[m] += MsSince(t0);
      palm_calls[m] += trackers[m]->times().palm_ms > 0;
      hands[m] += frame[m].right.present + frame[m].left.present;
    }
    fewer += frame[1].right.present + frame[1].left.present <
             frame[0].right.present + frame[0].left.present;
    ++frames;
  }
  if (frames == 0) return (*error = video + ": no frames", false);
  std::printf("\npalm detection policy, 2 threads, %d frames alternating (decode excluded):\n",
              frames);
  for (int m = 0; m < 2; ++m)
    std::printf(
        "palm every %-3d %7.2f ms/frame mean  x%.2f  palm on %5.1f%% of frames, "
        "%.2f hands per frame\n",
        m == 0 ? 1 : palm_every, total_ms[m] / frames, total_ms[0] / total_ms[m],
        100.0 * palm_calls[m] / frames, double(hands[m]) / frames);
  std::printf("frames where palm every %d has fewer hands: %d (%.2f%%)\n", palm_every, fewer,
              100.0 * fewer / frames);
  return true;
}

// See main(): the visual trackers side by side on the same frames and hand
// masks (one hand tracker at 1 thread feeds them; which runs first rotates by
// frame): the two-view chain with each solver, and the keyframe odometry;
// thread CPU ms per frame of each.
bool VisualSolvers(const std::string& video, const wc::HandTrackerOptions& hand_model,
                   std::string* error) {
  constexpr int kTrackers = 3;
  const char* names[kTrackers] = {"two-view, --solver rotation", "two-view, --solver select",
                                  "odometry"};
  std::unique_ptr<wc::VisualRotation> trackers[kTrackers];
  for (int m = 0; m < kTrackers; ++m) {
    wc::VisualOptions options;
    if (m == 0) options.solver = wc::RotationSolver::kRotationOnly;
    if (m == 2) options.tracker = wc::VisualTracker::kOdometry;
    if (!(trackers[m] = wc::VisualRotation::Create(options, error))) return false;
  }
  std::vector<double> ms[kTrackers];
  int fits[kTrackers] = {};
  const wc::FrameObserver observe = [&](const wc::ImageView& image, const wc::Intrinsics& k,
                                        const wc::Frame& f,
                                        const std::vector<wc::HandObservation>& hands,
                                        std::string* err) {
    for (int i = 0; i < kTrackers; ++i) {
      const int m = static_cast<int>((f.index + i) % kTrackers);
      wc::VisualStep step;
      const double cpu0 = CpuMs(CLOCK_THREAD_CPUTIME_ID);
      if (!trackers[m]->Process(image, k, hands, f.index, f.time, &step, err)) return false;
      ms[m].push_back(CpuMs(CLOCK_THREAD_CPUTIME_ID) - cpu0);
      fits[m] += step.valid;
    }
    return true;
  };
  wc::ExtractOptions options;
  options.tracker = hand_model;
  options.tracker.threads = 1;
  wc::Sequence seq;
  wc::ExtractStats stats;
  if (!wc::ExtractSequence(video, options, nullptr, observe, &seq, &stats, error)) return false;
  if (ms[0].empty()) return (*error = video + ": no frames", false);
  std::printf("\nvisual trackers, side by side on %zu frames (thread CPU ms per frame):\n",
              ms[0].size());
  double mean[kTrackers] = {};
  for (int m = 0; m < kTrackers; ++m)
    for (double x : ms[m]) mean[m] += x / ms[m].size();
  for (int m = 0; m < kTrackers; ++m) {
    std::vector<double> sorted = ms[m];
    std::sort(sorted.begin(), sorted.end());
    std::printf("%-28s median %6.2f  mean %6.2f  p90 %6.2f  max %7.2f  x%.2f mean  "
                "(%d frames with a rotation)\n",
                names[m], wc::Median(ms[m]), mean[m], sorted[sorted.size() * 9 / 10],
                sorted.back(), mean[m] / mean[1], fits[m]);
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string video, model_name = "full";
  int repeats = 30, palm_every = 5;
  wc::HandTrackerOptions hand_model;  // the hand model options of every pass
  std::optional<int> float_ops, float_tail;  // unset: the model's own (SetHandModel)
  bool avx2_kernels = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--model" && i + 1 < argc)
      model_name = argv[++i];
    else if (arg == "--int8-float-ops" && i + 1 < argc)
      float_ops = std::atoi(argv[++i]);
    else if (arg == "--int8-float-tail" && i + 1 < argc)
      float_tail = std::atoi(argv[++i]);
    else if (arg == "--repeats" && i + 1 < argc)
      repeats = std::atoi(argv[++i]);
    else if (arg == "--palm-every" && i + 1 < argc)
      palm_every = std::atoi(argv[++i]);
    else if (arg == "--avx2-kernels")
      avx2_kernels = true;
    else if (!arg.empty() && arg[0] != '-')
      video = arg;
    else {
      std::fprintf(stderr,
                   "usage: %s [VIDEO] [--model full|lite|int8] [--repeats N] [--palm-every K] "
                   "[--avx2-kernels] [--int8-float-ops K] [--int8-float-tail T]\n",
                   argv[0]);
      return 2;
    }
  }
  std::string error;
  if (!wc::SetHandModel(model_name, &hand_model, &error)) {
    std::fprintf(stderr, "vision-bench: %s\n", error.c_str());
    return 2;
  }
  if (float_ops) hand_model.int8_float_ops = *float_ops;
  if (float_tail) hand_model.int8_float_tail = *float_tail;
  if (!hand_model.IsValid(&error)) {
    std::fprintf(stderr, "vision-bench: %s\n", error.c_str());
    return 2;
  }
  const std::string variant = hand_model.lite ? "lite" : "full";
  wc::vision::Int8Calibration int8_ranges;
  wc::vision::XnnOptions landmark_xnn;
  if (hand_model.int8_landmarks) {
    if (!int8_ranges.FromJson(wc::vision::ShippedLandmarkInt8Ranges(), "shipped", &error)) {
      std::fprintf(stderr, "vision-bench: %s\n", error.c_str());
      return 1;
    }
    landmark_xnn.int8 = &int8_ranges;
    landmark_xnn.int8_float_ops = hand_model.int8_float_ops;
    landmark_xnn.int8_float_tail = hand_model.int8_float_tail;
  }
  if (avx2_kernels && !wc::vision::LimitXnnKernelsToAvx2(&error)) {
    std::fprintf(stderr, "vision-bench: --avx2-kernels: %s\n", error.c_str());
    return 1;
  }
  if (video.empty()) {
    video = wc::vision::CacheDir() + "/bench/hands_1080p.mp4";
    if (!std::ifstream(video) && !MakeVideo(video)) return 1;
  }
  auto load = [&](const std::string& name) {
    auto m = std::make_shared<wc::vision::Model>();
    if (!wc::vision::LoadTfliteModel(wc::vision::ModelFilePath(name + "_" + variant), m.get(),
                                     &error)) {
      std::fprintf(stderr, "vision-bench: %s\n", error.c_str());
      std::exit(1);
    }
    return m;
  };
  const auto palm_model = load("palm_detection");
  const auto landmark_model = load("hand_landmark");

  // A GRU to time: trained for one epoch on a small simulated set (its
  // accuracy is irrelevant here, its cost per frame is what is measured).
  wc::Dataset sim;
  wc::SimParams sp;
  wc::SimPreset("taco", &sp);
  sp.subjects = 2;
  sp.videos = 4;
  if (!wc::Simulate(sp, 1, &sim, &error)) {
    std::fprintf(stderr, "vision-bench: %s\n", error.c_str());
    return 1;
  }
  wc::Model gru;
  wc::TrainParams tp = wc::DefaultTrainParams();
  tp.max_epochs = 1;
  tp.progress = false;
  wc::TrainSummary summary;
  if (!wc::Train(sim, wc::DefaultModelConfig(), tp, &gru, &summary, &error)) {
    std::fprintf(stderr, "vision-bench: GRU: %s\n", error.c_str());
    return 1;
  }

  cv::VideoCapture probe(video, cv::CAP_FFMPEG);
  cv::Mat first;
  if (!probe.isOpened() || !probe.read(first)) {
    std::fprintf(stderr, "vision-bench: %s: cannot decode\n", video.c_str());
    return 1;
  }
  const int frames_total = static_cast<int>(probe.get(cv::CAP_PROP_FRAME_COUNT));
  std::printf("CPU: %s\n", wc::bench::CpuAndBuild(avx2_kernels).c_str());
  std::printf("video %s: %dx%d, %d frames; models %s (int8 float ops %d, tail %d); %d repeats "
              "per stage\n",
              video.c_str(), first.cols, first.rows, frames_total, model_name.c_str(),
              hand_model.int8_float_ops, hand_model.int8_float_tail, repeats);

  Row rows[2];
  for (int threads : {1, 2}) {
    Row& r = rows[threads - 1];
    wc::vision::ThreadPool pool(threads);
    // Decode alone (OpenCV's FFmpeg backend, its default threading).
    {
      cv::VideoCapture cap(video, cv::CAP_FFMPEG);
      cv::Mat m;
      int n = 0;
      const auto t = Clock::now();
      while (n < 150 && cap.read(m)) ++n;
      r.decode = MsSince(t) / std::max(n, 1);
    }
    std::unique_ptr<wc::vision::PalmDetector> palm;
    std::unique_ptr<wc::vision::HandLandmarker> landmarker;
    if (!wc::vision::PalmDetector::Create(palm_model, &pool, &palm, &error) ||
        !wc::vision::HandLandmarker::Create(landmark_model, &pool, &landmarker, &error,
                                            landmark_xnn)) {
      std::fprintf(stderr, "vision-bench: %s\n", error.c_str());
      return 1;
    }
    std::vector<wc::vision::PalmDetection> palms;
    palm->Detect(first, 0.5, &palms, &error);  // warm up
    auto t = Clock::now();
    double cpu = CpuMs(CLOCK_PROCESS_CPUTIME_ID);
    for (int i = 0; i < repeats; ++i) palm->Detect(first, 0.5, &palms, &error);
    r.palm = MsSince(t) / repeats;
    r.cpu_palm = (CpuMs(CLOCK_PROCESS_CPUTIME_ID) - cpu) / repeats;
    if (palms.empty()) {
      std::fprintf(stderr, "vision-bench: no palm in the first frame\n");
      return 1;
    }
    wc::vision::HandLandmarks hand;
    const wc::vision::RotatedRect roi = wc::vision::PalmToRoi(palms[0]);
    landmarker->Run(first, roi, &hand, &error);
    t = Clock::now();
    cpu = CpuMs(CLOCK_PROCESS_CPUTIME_ID);
    for (int i = 0; i < repeats; ++i) landmarker->Run(first, roi, &hand, &error);
    const double per_hand = MsSince(t) / repeats;
    r.cpu_landmark = (CpuMs(CLOCK_PROCESS_CPUTIME_ID) - cpu) / repeats;
    const wc::Intrinsics k =
        wc::IntrinsicsFromFov(wc::kDefaultHorizontalFovDeg, first.cols, first.rows);
    std::array<wc::Vec3, wc::kJointsPerHand> camera;
    t = Clock::now();
    for (int i = 0; i < repeats * 10; ++i) wc::LiftHand(hand.world, hand.image, k, &camera);
    const double pnp_per_hand = MsSince(t) / (repeats * 10);

    // End to end with tracking: decode thread + tracker, as `extract` runs.
    wc::ExtractOptions options;
    options.tracker = hand_model;
    options.tracker.threads = threads;
    wc::Sequence seq;
    wc::ExtractStats stats;
    const double main0 = CpuMs(CLOCK_THREAD_CPUTIME_ID), process0 = CpuMs(CLOCK_PROCESS_CPUTIME_ID);
    const bool extracted = wc::ExtractSequence(video, options, nullptr, &seq, &stats, &error);
    r.cpu_main = (CpuMs(CLOCK_THREAD_CPUTIME_ID) - main0) / std::max<int64_t>(stats.frames, 1);
    r.cpu_process =
        (CpuMs(CLOCK_PROCESS_CPUTIME_ID) - process0) / std::max<int64_t>(stats.frames, 1);
    if (!extracted) {
      std::fprintf(stderr, "vision-bench: %s\n", error.c_str());
      return 1;
    }
    int64_t hands = 0;
    for (const auto& f : seq.frames) hands += f.right.present + f.left.present;
    r.hands_per_frame = static_cast<double>(hands) / stats.frames;
    r.landmark = stats.landmark_ms / stats.frames;  // includes the refinement passes
    r.palm_frames = static_cast<double>(stats.palm_frames) / stats.frames;
    r.pnp = pnp_per_hand * r.hands_per_frame;
    r.fps = stats.frames / stats.seconds;
    t = Clock::now();
    const auto predictions = gru.Predict(seq);
    const double gru_ms = MsSince(t);
    r.gru = gru_ms / stats.frames;
    r.fps_gru = stats.frames / (stats.seconds + gru_ms / 1000);
    // The same model streaming, one frame at a time (a live camera).
    auto online = wc::OnlinePredictor::Create(gru, wc::PredictOptions(), &error);
    if (!online) {
      std::fprintf(stderr, "vision-bench: %s\n", error.c_str());
      return 1;
    }
    t = Clock::now();
    for (const wc::Frame& f : seq.frames) online->Push(f);
    r.gru_online = MsSince(t) / stats.frames;
    // Again with the visual rotation in the pass, on the tracking thread.
    auto visual = wc::VisualRotation::Create(wc::VisualOptions(), &error);
    std::vector<double> visual_ms, visual_cpu;
    const wc::FrameObserver observe =
        [&](const wc::ImageView& image, const wc::Intrinsics& k, const wc::Frame& f,
            const std::vector<wc::HandObservation>& hands, std::string* err) {
          wc::VisualStep step;
          const double cpu0 = CpuMs(CLOCK_THREAD_CPUTIME_ID);
          if (!visual->Process(image, k, hands, f.index, f.time, &step, err)) return false;
          visual_cpu.push_back(CpuMs(CLOCK_THREAD_CPUTIME_ID) - cpu0);
          visual_ms.push_back(visual->last_ms());
          return true;
        };
    wc::Sequence with_visual;
    if (!visual ||
        !wc::ExtractSequence(video, options, nullptr, observe, &with_visual, &stats, &error)) {
      std::fprintf(stderr, "vision-bench: %s\n", error.c_str());
      return 1;
    }
    r.visual = wc::Median(visual_ms);
    r.cpu_visual = wc::Median(visual_cpu);
    r.fps_visual = stats.frames / stats.seconds;
    std::printf(
        "threads %d: landmark %.2f ms per hand (alone), %.2f hands per frame, "
        "palm detection on %.0f%% of frames\n",
        threads, per_hand, r.hands_per_frame, 100 * r.palm_frames);
    std::fflush(stdout);
  }
  std::printf("\n%-44s %10s %10s\n", "stage (ms per frame)", "1 thread", "2 threads");
  auto line = [&](const char* name, double a, double b) {
    std::printf("%-44s %10.2f %10.2f\n", name, a, b);
  };
  line("decode (OpenCV/FFmpeg, alone)", rows[0].decode, rows[1].decode);
  line("palm detection (one call)", rows[0].palm, rows[1].palm);
  line("hand landmarks (all hands, in the run)", rows[0].landmark, rows[1].landmark);
  line("PnP lifting (all hands)", rows[0].pnp, rows[1].pnp);
  line("GRU prediction (whole video, per frame)", rows[0].gru, rows[1].gru);
  line("GRU online (OnlinePredictor, per frame)", rows[0].gru_online, rows[1].gru_online);
  line("end to end with tracking, frames/s", rows[0].fps, rows[1].fps);
  line("end to end with tracking + GRU, frames/s", rows[0].fps_gru, rows[1].fps_gru);
  line("visual rotation (median, in the run)", rows[0].visual, rows[1].visual);
  line("end to end with tracking + visual, frames/s", rows[0].fps_visual, rows[1].fps_visual);
  std::printf("\nCPU time, immune to other load on the machine (ms per frame)\n");
  line("palm detection (one call, all threads)", rows[0].cpu_palm, rows[1].cpu_palm);
  line("hand landmark (one hand, all threads)", rows[0].cpu_landmark, rows[1].cpu_landmark);
  line("tracking thread, end to end", rows[0].cpu_main, rows[1].cpu_main);
  line("visual rotation (median, its thread)", rows[0].cpu_visual, rows[1].cpu_visual);
  line("whole process (decode threads too)", rows[0].cpu_process, rows[1].cpu_process);
  // With the decoder on its own thread, two free cores would run at the rate
  // of the busier of (tracking thread) and (everything else), and at most at
  // 2 cores' worth of CPU time.
  auto bound = [](const Row& r) {
    const double rest = r.cpu_process - r.cpu_main;
    return 1000.0 / std::max({r.cpu_main, rest, r.cpu_process / 2});
  };
  line("frames/s two idle cores could sustain", bound(rows[0]), bound(rows[1]));

  // Two tracked hands, side by side in one loop: on two threads with each
  // hand on its own thread (the default), on two threads with each inference
  // split over both, and on one thread; then the hand models (full, int8,
  // lite) at 2 threads.
  const cv::Mat two_hands = cv::imread(wc::vision::TestImagePath("2009_004587.jpg"));
  std::vector<std::pair<std::string, wc::HandTrackerOptions>> modes(3);
  for (int mode = 0; mode < 3; ++mode) {
    wc::HandTrackerOptions& options = modes[mode].second;
    options = hand_model;
    options.threads = mode == 2 ? 1 : 2;
    options.parallel_hands = mode == 0;
  }
  modes[0].first = "2 threads, one hand per thread (default)";
  modes[1].first = "2 threads, each inference split";
  modes[2].first = "1 thread";
  if (!TwoTrackedHands(two_hands, modes, modes.size() - 1, repeats, &error)) {
    std::fprintf(stderr, "vision-bench: %s\n", error.c_str());
    return 1;
  }
  modes.clear();
  for (const char* name : {"full", "int8", "lite"}) {
    wc::HandTrackerOptions options;
    options.threads = 2;
    if (!wc::SetHandModel(name, &options, &error)) return 1;
    modes.push_back({std::string("hand model ") + name + ", 2 threads", options});
  }
  if (hand_model.int8_landmarks && (hand_model.int8_float_ops != wc::kInt8FloatOps ||
                                    hand_model.int8_float_tail != wc::kInt8FloatTail)) {
    wc::HandTrackerOptions options = hand_model;
    options.threads = 2;
    modes.push_back({"hand model int8, float ops " + std::to_string(options.int8_float_ops) +
                         ", tail " + std::to_string(options.int8_float_tail) + ", 2 threads",
                     options});
  }
  if (!TwoTrackedHands(two_hands, modes, 0, repeats, &error)) {
    std::fprintf(stderr, "vision-bench: %s\n", error.c_str());
    return 1;
  }
  // The palm detection policy, side by side in one loop: every frame of the
  // video goes through a tracker with palm_every 1 (MediaPipe's rule) and one
  // with palm_every K, alternately, at 2 threads; mean wall ms per frame
  // (palm detection makes the per-frame cost bimodal, so the mean is what
  // sets the rate), palm calls, and frames where the K tracker has fewer
  // hands (re-acquisitions it missed or delayed).
  if (!PalmPolicy(video, hand_model, palm_every, &error)) {
    std::fprintf(stderr, "vision-bench: %s\n", error.c_str());
    return 1;
  }
  if (!VisualSolvers(video, hand_model, &error)) {
    std::fprintf(stderr, "vision-bench: %s\n", error.c_str());
    return 1;
  }
  double load_avg[1] = {0};
  if (getloadavg(load_avg, 1) == 1)
    std::printf("(load average at the end: %.2f on %d cores)\n", load_avg[0],
                static_cast<int>(std::thread::hardware_concurrency()));
  return 0;
}
