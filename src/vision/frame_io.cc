// FrameReader (OpenCV videoio or an image folder, decoded on a background
// thread) and OverlayWriter (landmarks drawn over frames, video or JPEGs).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <mutex>
#include <thread>

#include "data/file_names.h"
#include "wristcompass/vision.h"

namespace wc {
namespace {

namespace fs = std::filesystem;

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool IsImageFile(const fs::path& p) {
  static const char* kExt[] = {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp"};
  const std::string ext = Lower(p.extension().string());
  return std::any_of(std::begin(kExt), std::end(kExt), [&](const char* e) { return ext == e; });
}

class ReaderImpl : public FrameReader {
 public:
  ~ReaderImpl() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    not_full_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

  bool Open(const std::string& path, double image_fps, std::string* error) {
    std::error_code ec;
    if (fs::is_directory(path, ec) || (fs::is_regular_file(path, ec) && IsImageFile(path))) {
      if (fs::is_directory(path, ec)) {
        for (const auto& entry : fs::directory_iterator(path, ec))
          if (entry.is_regular_file() && IsImageFile(entry.path()))
            files_.push_back(entry.path().string());
      } else {
        files_.push_back(path);
      }
      if (files_.empty()) {
        *error = path + ": no image files (.jpg .jpeg .png .bmp .tif .tiff .webp)";
        return false;
      }
      NumberImages();
      if (!(image_fps > 0)) {
        *error = "the frame rate for images must be positive";
        return false;
      }
      info_.fps = image_fps;
      info_.frame_count = static_cast<int64_t>(files_.size());
    } else {
      if (!fs::exists(path, ec)) {
        *error = path + ": no such file or folder";
        return false;
      }
      if (!capture_.open(path, cv::CAP_FFMPEG) || !capture_.isOpened()) {
        *error = path + ": cannot open the video (not a format FFmpeg can decode?)";
        return false;
      }
      info_.is_video = true;
      info_.fps = capture_.get(cv::CAP_PROP_FPS);
      if (!(info_.fps > 0 && info_.fps < 1000)) info_.fps = 30.0;
      const double count = capture_.get(cv::CAP_PROP_FRAME_COUNT);
      info_.frame_count = count > 0 ? static_cast<int64_t>(count) : -1;
    }
    // Decode the first frame now, so that the size is known and a source
    // without a single good frame fails here.
    Item first;
    if (!Decode(&first)) {
      *error = path + ": no frame could be decoded" +
               (last_skip_reason_.empty() ? "" : " (" + last_skip_reason_ + ")");
      return false;
    }
    info_.width = first.image.cols;
    info_.height = first.image.rows;
    queue_.push_back(std::move(first));
    thread_ = std::thread([this] { Loop(); });
    return true;
  }

  const Info& info() const override { return info_; }

  bool Next(ImageView* image, int64_t* index, double* time) override {
    std::unique_lock<std::mutex> lock(mutex_);
    not_empty_.wait(lock, [this] { return !queue_.empty() || done_; });
    if (queue_.empty()) return false;
    current_ = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    not_full_.notify_one();
    *image = {current_.image.data, current_.image.cols, current_.image.rows,
              current_.image.step[0]};
    *index = current_.index;
    *time = current_.time;
    return true;
  }

  int64_t skipped() const override { return skipped_; }
  std::string last_skip_reason() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_skip_reason_;
  }
  double decode_ms() const override { return decode_ns_ * 1e-6; }

 private:
  struct Item {
    cv::Mat image;
    int64_t index = 0;
    double time = 0;
  };
  static constexpr size_t kAhead = 3;
  // Tolerated run of undecodable video frames before the stream counts as ended.
  static constexpr int kMaxBadRun = 16;

  // A frame's index is the number in its file name when every name has one
  // and no two share it (EPIC's frame_0000000001.jpg is frame 1, as EPIC
  // Fields' poses say; frame_9 comes before frame_10); otherwise its
  // position in name order. Sorts files_ accordingly.
  void NumberImages() {
    std::vector<std::pair<int64_t, std::string>> numbered;
    for (const std::string& f : files_) {
      int64_t n = 0;
      if (!TrailingInteger(f, &n)) break;
      numbered.emplace_back(n, f);
    }
    std::sort(numbered.begin(), numbered.end());
    bool distinct = numbered.size() == files_.size();
    for (size_t i = 1; distinct && i < numbered.size(); ++i)
      distinct = numbered[i].first != numbered[i - 1].first;
    if (!distinct) {
      std::sort(files_.begin(), files_.end());
      return;
    }
    for (size_t i = 0; i < numbered.size(); ++i) {
      files_[i] = numbered[i].second;
      numbers_.push_back(numbered[i].first);
    }
  }

  // Decodes the next good frame; false at the end.
  bool Decode(Item* item) {
    const auto start = std::chrono::steady_clock::now();
    bool ok = false;
    if (!info_.is_video) {
      while (next_ < static_cast<int64_t>(files_.size()) && !ok) {
        const int64_t i = next_++;
        item->image = cv::imread(files_[i], cv::IMREAD_COLOR);
        if (item->image.empty()) {
          ++skipped_;
          std::lock_guard<std::mutex> lock(mutex_);
          last_skip_reason_ = files_[i] + ": cannot be decoded";
          continue;
        }
        item->index = numbers_.empty() ? i : numbers_[i];
        ok = true;
      }
    } else {
      // A read that fails before the end is a bad frame only if a later read
      // succeeds; failures at the end are the end.
      int bad = 0;
      while (!ok && bad <= kMaxBadRun) {
        if (capture_.read(item->image) && !item->image.empty()) {
          ok = true;
          if (bad > 0) {
            skipped_ += bad;
            std::lock_guard<std::mutex> lock(mutex_);
            last_skip_reason_ = "frame " + std::to_string(next_) + ": cannot be decoded";
          }
          next_ += bad;
          item->index = next_++;
        } else if (info_.frame_count > 0 && next_ + bad < info_.frame_count) {
          ++bad;
        } else {
          break;
        }
      }
    }
    if (ok) item->time = item->index / info_.fps;
    decode_ns_ += std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::steady_clock::now() - start)
                      .count();
    return ok;
  }

  void Loop() {
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        not_full_.wait(lock, [this] { return queue_.size() < kAhead || stop_; });
        if (stop_) break;
      }
      Item item;
      const bool ok = Decode(&item);
      std::lock_guard<std::mutex> lock(mutex_);
      if (!ok) break;
      queue_.push_back(std::move(item));
      not_empty_.notify_one();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
    not_empty_.notify_all();
  }

  Info info_;
  cv::VideoCapture capture_;
  std::vector<std::string> files_;
  std::vector<int64_t> numbers_;  // frame index of each file; empty: by position
  int64_t next_ = 0;              // decoder thread only (and Open)
  std::atomic<int64_t> skipped_{0};
  std::atomic<int64_t> decode_ns_{0};
  mutable std::mutex mutex_;
  std::condition_variable not_empty_, not_full_;
  std::deque<Item> queue_;
  bool done_ = false, stop_ = false;
  std::string last_skip_reason_;
  Item current_;
  std::thread thread_;
};

// The 21-joint hand skeleton (MediaPipe's HAND_CONNECTIONS).
constexpr int kBones[][2] = {{0, 1},   {1, 2},   {2, 3},   {3, 4},   {0, 5},   {5, 6},   {6, 7},
                             {7, 8},   {5, 9},   {9, 10},  {10, 11}, {11, 12}, {9, 13},  {13, 14},
                             {14, 15}, {15, 16}, {13, 17}, {0, 17},  {17, 18}, {18, 19}, {19, 20}};

class OverlayImpl : public OverlayWriter {
 public:
  bool Open(const std::string& path, int width, int height, double fps, std::string* error) {
    path_ = path;
    size_ = cv::Size(width, height);
    const std::string ext = Lower(fs::path(path).extension().string());
    video_ = ext == ".mp4" || ext == ".avi" || ext == ".mkv" || ext == ".mov";
    std::error_code ec;
    if (!video_) {
      fs::create_directories(path, ec);
      if (!fs::is_directory(path, ec)) {
        *error = path + ": cannot create the overlay folder";
        return false;
      }
      return true;
    }
    const fs::path p(path);
    temp_ = (p.parent_path() / (p.stem().string() + ".partial" + ext)).string();
    const int fourccs[] = {ext == ".avi" ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                                         : cv::VideoWriter::fourcc('a', 'v', 'c', '1'),
                           cv::VideoWriter::fourcc('m', 'p', '4', 'v')};
    for (int fourcc : fourccs)
      if (writer_.open(temp_, cv::CAP_FFMPEG, fourcc, fps, size_)) return true;
    *error = path + ": cannot create the overlay video";
    return false;
  }

  bool Write(const ImageView& frame, int64_t index, const std::vector<HandObservation>& hands,
             std::string* error) override {
    const cv::Mat src(frame.height, frame.width, CV_8UC3, const_cast<uint8_t*>(frame.data),
                      frame.stride);
    src.copyTo(canvas_);
    const int thick = std::max(1, std::min(canvas_.cols, canvas_.rows) / 300);
    for (const HandObservation& h : hands) {
      const cv::Scalar colour = h.right ? cv::Scalar(40, 40, 230) : cv::Scalar(230, 140, 30);
      auto pt = [&](int j) { return cv::Point2d(h.image[j].x(), h.image[j].y()); };
      for (const auto& b : kBones)
        cv::line(canvas_, pt(b[0]), pt(b[1]), colour, thick, cv::LINE_AA);
      for (int j = 0; j < kJointsPerHand; ++j)
        cv::circle(canvas_, pt(j), j == 0 ? 3 * thick + 2 : thick + 1, colour, -1, cv::LINE_AA);
      char label[96];
      std::snprintf(label, sizeof(label), "%s %.2f  z %.2f m", h.right ? "R" : "L",
                    h.right ? h.right_score : 1 - h.right_score, h.camera[0].z());
      cv::putText(canvas_, label, pt(0) + cv::Point2d(6 * thick, 4 * thick),
                  cv::FONT_HERSHEY_SIMPLEX, 0.4 * thick, colour, thick, cv::LINE_AA);
    }
    if (video_) {
      if (canvas_.size() != size_) cv::resize(canvas_, canvas_, size_);
      writer_.write(canvas_);
      return true;
    }
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%06lld.jpg", static_cast<long long>(index));
    const std::string file = (fs::path(path_) / name).string();
    if (!cv::imwrite(file, canvas_)) {
      *error = file + ": cannot write the overlay image";
      return false;
    }
    return true;
  }

  bool Close(std::string* error) override {
    if (!video_) return true;
    writer_.release();
    std::error_code ec;
    fs::rename(temp_, path_, ec);
    if (ec) {
      *error = path_ + ": cannot finish the overlay video: " + ec.message();
      return false;
    }
    return true;
  }

 private:
  std::string path_, temp_;
  cv::Size size_;
  bool video_ = false;
  cv::VideoWriter writer_;
  cv::Mat canvas_;
};

}  // namespace

int64_t ProbeFrameCount(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    int64_t n = 0;
    for (const auto& entry : fs::directory_iterator(path, ec))
      n += entry.is_regular_file() && IsImageFile(entry.path());
    return ec ? -1 : n;
  }
  if (fs::is_regular_file(path, ec) && IsImageFile(path)) return 1;
  cv::VideoCapture capture;
  if (!fs::is_regular_file(path, ec) || !capture.open(path, cv::CAP_FFMPEG)) return -1;
  const double count = capture.get(cv::CAP_PROP_FRAME_COUNT);
  return count > 0 ? static_cast<int64_t>(count) : -1;
}

std::unique_ptr<FrameReader> FrameReader::Open(const std::string& path, double image_fps,
                                               std::string* error) {
  auto reader = std::make_unique<ReaderImpl>();
  if (!reader->Open(path, image_fps, error)) return nullptr;
  return reader;
}

std::unique_ptr<OverlayWriter> OverlayWriter::Open(const std::string& path, int width, int height,
                                                   double fps, std::string* error) {
  auto writer = std::make_unique<OverlayImpl>();
  if (!writer->Open(path, width, height, fps, error)) return nullptr;
  return writer;
}

}  // namespace wc
