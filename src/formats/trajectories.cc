// Rotation-only trajectories for outside tools: TUM (camera-to-world, scalar
// last) and COLMAP images.txt (world-to-camera, scalar first); both ways.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "wristcompass/internal/atomic_file.h"
#include "data/csv_field.h"
#include "formats/io_util.h"
#include "wristcompass/formats.h"

namespace wc {
namespace {

std::vector<std::string> Tokens(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> t;
  std::string s;
  while (in >> s) t.push_back(s);
  return t;
}

Frame GtFrame(int64_t index, double time, const Mat3& world_R_cam) {
  Frame f;
  f.index = index;
  f.time = time;
  f.world_R_cam = world_R_cam;
  return f;
}

std::string FrameName(int64_t index) {
  char name[64];
  std::snprintf(name, sizeof name, "frame_%010lld.jpg", static_cast<long long>(index));
  return name;
}

std::string TumHeader(const std::string& video) {
  return "# WristCompass camera orientation, video " + video +
         "\n# timestamp tx ty tz qx qy qz qw  (world_R_cam; rotation only: t = 0)\n";
}

std::string TumRow(double time, const Mat3& world_R_cam) {
  const QuatWxyz q = MatrixToQuat(world_R_cam);
  return formats::FormatDouble(time) + " 0 0 0 " + formats::FormatDouble(q.x) + " " +
         formats::FormatDouble(q.y) + " " + formats::FormatDouble(q.z) + " " +
         formats::FormatDouble(q.w) + "\n";
}

}  // namespace

bool WriteTum(const std::string& path, const Sequence& sequence, std::string* error) {
  std::string s = TumHeader(sequence.video);
  for (const Frame& f : sequence.frames)
    if (f.world_R_cam) s += TumRow(f.time, *f.world_R_cam);
  return WriteFileAtomic(path, s, error);
}

struct RotationWriter::State {
  explicit State(const std::string& path) : file(path) {}
  AtomicFile file;
  bool tum = false;
  std::string video;  // as a CSV field
};

RotationWriter::RotationWriter() = default;
RotationWriter::~RotationWriter() = default;

std::unique_ptr<RotationWriter> RotationWriter::Create(const std::string& path,
                                                       const std::string& format,
                                                       const std::string& video,
                                                       std::string* error) {
  if (format != "csv" && format != "tum") {
    *error = "--format: expected csv or tum, got '" + format + "'";
    return nullptr;
  }
  std::unique_ptr<RotationWriter> w(new RotationWriter());
  w->state_ = std::make_unique<State>(path);
  w->state_->tum = format == "tum";
  AppendCsvField(&w->state_->video, video);
  w->state_->file.stream() << (w->state_->tum ? TumHeader(video)
                                              : "video,frame,time,qw,qx,qy,qz\n");
  return w;
}

void RotationWriter::Write(int64_t frame, double time, const std::optional<Mat3>& world_R_cam) {
  std::ostream& out = state_->file.stream();
  if (state_->tum) {
    if (world_R_cam) out << TumRow(time, *world_R_cam);
    return;
  }
  char buf[192];
  std::snprintf(buf, sizeof(buf), ",%lld,%.6f", static_cast<long long>(frame), time);
  out << state_->video << buf;
  if (!world_R_cam) {
    out << ",,,,\n";
    return;
  }
  const QuatWxyz q = MatrixToQuat(*world_R_cam);
  std::snprintf(buf, sizeof(buf), ",%.9f,%.9f,%.9f,%.9f\n", q.w, q.x, q.y, q.z);
  out << buf;
}

bool RotationWriter::Commit(std::string* error) { return state_->file.Commit(error); }

bool ReadTum(const std::string& path, const FormatOptions& options, Dataset* out,
             std::string* error) {
  std::string text;
  if (!formats::ReadTextFile(path, &text, error)) return false;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  Sequence seq;
  seq.video = !options.video.empty() ? options.video : formats::Stem(path);
  static const char* kFields[8] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  while (std::getline(in, line)) {
    ++number;
    const std::vector<std::string> t = Tokens(line);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string where = path + ":" + std::to_string(number);
    if (t.size() != 8) {
      *error = where + ": expected 8 fields 'timestamp tx ty tz qx qy qz qw', found " +
               std::to_string(t.size());
      return false;
    }
    double v[8];
    for (int k = 0; k < 8; ++k) {
      if (!formats::ParseDouble(t[k], &v[k]) || !std::isfinite(v[k])) {
        *error = where + ": field " + kFields[k] + ": '" + t[k] + "' is not a number";
        return false;
      }
    }
    Mat3 R;
    if (!formats::QuatFromFile(v[7], v[4], v[5], v[6], where + ": fields qx..qw", &R, error))
      return false;
    const int64_t index = std::llround(v[0] * options.fps);
    if (!seq.frames.empty() && index <= seq.frames.back().index) {
      *error = where + ": field timestamp: not after the previous pose by one frame";
      return false;
    }
    seq.frames.push_back(GtFrame(index, v[0], R));
  }
  if (seq.frames.empty()) {
    *error = path + ": no poses";
    return false;
  }
  *out = Dataset();
  out->sequences.push_back(std::move(seq));
  return true;
}

bool WriteColmapImages(const std::string& path, const Dataset& data, std::string* error) {
  std::string body;
  int id = 0;
  for (const Sequence& seq : data.sequences) {
    for (const Frame& f : seq.frames) {
      if (!f.world_R_cam) continue;
      const QuatWxyz q = MatrixToQuat(f.world_R_cam->transpose());  // cam_R_world
      body += std::to_string(++id) + " " + formats::FormatDouble(q.w) + " " +
              formats::FormatDouble(q.x) + " " + formats::FormatDouble(q.y) + " " +
              formats::FormatDouble(q.z) + " 0 0 0 1 " + seq.video + "/" + FrameName(f.index) +
              "\n\n";
    }
  }
  const std::string header =
      "# Image list with two lines of data per image:\n"
      "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
      "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
      "# WristCompass: world-to-camera rotation only (TX, TY, TZ = 0)\n"
      "# Number of images: " +
      std::to_string(id) + ", mean observations per image: 0\n";
  return WriteFileAtomic(path, header + body, error);
}

bool ReadColmapImages(const std::string& path, const FormatOptions& options, Dataset* out,
                      std::string* error) {
  std::string text;
  if (!formats::ReadTextFile(path, &text, error)) return false;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  bool points_next = false;
  std::map<std::string, std::map<int64_t, Mat3>> videos;
  std::vector<std::string> order;
  static const char* kFields[9] = {"IMAGE_ID", "QW", "QX", "QY",       "QZ",
                                   "TX",       "TY", "TZ", "CAMERA_ID"};
  const std::string default_video =
      !options.video.empty() ? options.video : formats::ParentName(path, 1);
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line[0] == '#') continue;
    if (points_next) {  // the POINTS2D line that follows every image line
      points_next = false;
      continue;
    }
    const std::vector<std::string> t = Tokens(line);
    if (t.empty()) continue;
    const std::string where = path + ":" + std::to_string(number);
    if (t.size() != 10) {
      *error = where + ": expected 'IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME', found " +
               std::to_string(t.size()) + " fields";
      return false;
    }
    double v[9];
    for (int k = 0; k < 9; ++k) {
      if (!formats::ParseDouble(t[k], &v[k]) || !std::isfinite(v[k])) {
        *error = where + ": field " + kFields[k] + ": '" + t[k] + "' is not a number";
        return false;
      }
    }
    Mat3 cam_R_world;
    if (!formats::QuatFromFile(v[1], v[2], v[3], v[4], where + ": fields QW..QZ", &cam_R_world,
                               error))
      return false;
    const std::string& name = t[9];
    const size_t slash = name.find_last_of('/');
    const std::string video = slash == std::string::npos ? default_video : name.substr(0, slash);
    int64_t index = 0;
    if (!formats::TrailingInteger(name, &index)) {
      *error = where + ": field NAME: '" + name + "' has no frame number";
      return false;
    }
    if (!videos.count(video)) order.push_back(video);
    if (!videos[video].emplace(index, cam_R_world).second) {
      *error = where + ": field NAME: frame " + std::to_string(index) + " of " + video +
               " appears twice";
      return false;
    }
    points_next = true;
  }
  if (order.empty()) {
    *error = path + ": no images";
    return false;
  }
  *out = Dataset();
  for (const std::string& video : order) {
    Sequence seq;
    seq.video = video;
    for (const auto& [index, R] : videos[video])
      seq.frames.push_back(GtFrame(index, index / options.fps, R.transpose()));
    out->sequences.push_back(std::move(seq));
  }
  return true;
}

bool ReadCentresCsv(const std::string& path, CentreTable* out, std::string* error) {
  formats::CsvTable t;
  if (!t.Load(path, ',', error) || !t.Require({"video", "frame", "x", "y", "z"}, error))
    return false;
  CentreTable centres;
  const int video = t.Column("video");
  for (size_t r = 0; r < t.rows(); ++r) {
    int64_t frame = 0;
    Vec3 c;
    if (!t.Integer(r, "frame", &frame, error) || !t.Number(r, "x", &c.x(), error) ||
        !t.Number(r, "y", &c.y(), error) || !t.Number(r, "z", &c.z(), error))
      return false;
    if (!c.allFinite() || !centres[t.Cell(r, video)].emplace(frame, c).second) {
      *error = t.Where(r, "frame") + (c.allFinite() ? ": frame given twice" : ": not finite");
      return false;
    }
  }
  *out = std::move(centres);
  return true;
}

}  // namespace wc
