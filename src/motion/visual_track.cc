// Whole-video visual tracks: chained into rotations, and written to / read
// from the visual track CSV.
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "wristcompass/csv.h"
#include "wristcompass/internal/atomic_file.h"
#include "wristcompass/motion.h"

namespace wc {
namespace {

bool Fail(const std::string& message, std::string* error) {
  *error = message;
  return false;
}

const char* const kColumns[] = {"video",   "frame",        "time",   "valid",     "qw",
                                "qx",      "qy",           "qz",     "keyframe",  "tracked",
                                "inliers", "residual_deg", "spread", "confidence"};
constexpr int kNumColumns = sizeof(kColumns) / sizeof(kColumns[0]);

// Fields of one line split at commas; a field in double quotes may hold commas
// and doubled quotes.
std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      fields.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      fields.emplace_back();
    } else if (c != '\r' || quoted) {
      fields.back() += c;
    }
  }
  return fields;
}

bool ParseField(const std::string& text, double* v) {
  if (text.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(*v);
}

std::string QuotedIfNeeded(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// One data row into `step`; false with the problem.
bool ParseRow(const std::vector<std::string>& f, const int col[kNumColumns], VisualStep* step,
              std::string* what) {
  double v[kNumColumns];
  for (int c = 1; c < kNumColumns; ++c)
    if (!ParseField(f[col[c]], &v[c])) {
      *what = std::string("column '") + kColumns[c] + "': not a finite number: '" + f[col[c]] + "'";
      return false;
    }
  if (v[1] != std::floor(v[1]) || v[1] < 0 || v[1] > 9e18) {
    *what = "column 'frame': not a non-negative integer";
    return false;
  }
  step->index = static_cast<int64_t>(v[1]);
  step->time = v[2];
  step->valid = v[3] != 0;
  const QuatWxyz q{v[4], v[5], v[6], v[7]};
  if (!IsUnitQuat(q)) {
    *what = "columns qw..qz: not a unit quaternion";
    return false;
  }
  step->prev_R_cam = QuatToMatrix(q);
  step->keyframe = v[8] != 0;
  for (int c : {9, 10})
    if (v[c] != std::floor(v[c]) || v[c] < 0 || v[c] > 1e9) {
      *what = std::string("column '") + (c == 9 ? "tracked" : "inliers") +
              "': not a count (an integer from 0 to 1e9)";
      return false;
    }
  step->tracked = static_cast<int>(v[9]);
  step->inliers = static_cast<int>(v[10]);
  step->residual_deg = v[11];
  step->spread = v[12];
  step->confidence = v[13];
  if (!(step->confidence >= 0 && step->confidence <= 1)) {
    *what = "column 'confidence': not in [0, 1]";
    return false;
  }
  return true;
}

}  // namespace

Sequence ChainVisualTrack(const VisualTrack& track) {
  Sequence seq;
  seq.video = track.video;
  Mat3 world_R_cam = Mat3::Identity();
  for (size_t i = 0; i < track.steps.size(); ++i) {
    const VisualStep& s = track.steps[i];
    if (i > 0 && s.valid) world_R_cam = ProjectToSO3(world_R_cam * s.prev_R_cam);
    Frame f;
    f.index = s.index;
    f.time = s.time;
    f.world_R_cam = world_R_cam;
    seq.frames.push_back(std::move(f));
  }
  return seq;
}

bool WriteVisualCsv(const std::string& path, const std::vector<VisualTrack>& tracks,
                    std::string* error) {
  std::string text;
  for (int c = 0; c < kNumColumns; ++c) text += std::string(c ? "," : "") + kColumns[c];
  text += "\n";
  char buf[320];
  for (const VisualTrack& t : tracks) {
    const std::string video = QuotedIfNeeded(t.video);
    for (const VisualStep& s : t.steps) {
      const QuatWxyz q = MatrixToQuat(s.prev_R_cam);
      std::snprintf(buf, sizeof(buf),
                    ",%" PRId64 ",%.6f,%d,%.10f,%.10f,%.10f,%.10f,%d,%d,%d,%.4f,%.4f,%.4f\n",
                    s.index, s.time, s.valid ? 1 : 0, q.w, q.x, q.y, q.z, s.keyframe ? 1 : 0,
                    s.tracked, s.inliers, s.residual_deg, s.spread, s.confidence);
      text += video + buf;
    }
  }
  return WriteFileAtomic(path, text, error);
}

bool ReadVisualCsv(const std::string& path, std::vector<VisualTrack>* out, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Fail(path + ": cannot open", error);
  std::string line;
  if (!std::getline(in, line)) return Fail(path + ":1: empty file, expected a header", error);
  const std::vector<std::string> header = SplitCsvLine(line);
  int col[kNumColumns];
  for (int c = 0; c < kNumColumns; ++c) {
    col[c] = -1;
    for (size_t h = 0; h < header.size(); ++h)
      if (header[h] == kColumns[c]) col[c] = static_cast<int>(h);
    if (col[c] < 0)
      return Fail(path + ":1: missing column '" + kColumns[c] + "' (not a visual track CSV)",
                  error);
  }
  std::vector<VisualTrack> tracks;
  std::map<std::string, size_t> by_video;
  for (int64_t number = 2; std::getline(in, line); ++number) {
    if (line.empty() || line == "\r") continue;
    const std::string where = path + ":" + std::to_string(number) + ": ";
    const std::vector<std::string> f = SplitCsvLine(line);
    if (f.size() != header.size())
      return Fail(where + std::to_string(f.size()) + " fields, the header has " +
                      std::to_string(header.size()),
                  error);
    VisualStep step;
    std::string what;
    if (f[col[0]].empty()) return Fail(where + "column 'video': empty", error);
    if (!ParseRow(f, col, &step, &what)) return Fail(where + what, error);
    auto it = by_video.find(f[col[0]]);
    if (it == by_video.end()) {
      it = by_video.emplace(f[col[0]], tracks.size()).first;
      tracks.emplace_back();
      tracks.back().video = f[col[0]];
    }
    VisualTrack& t = tracks[it->second];
    if (!t.steps.empty() && step.index <= t.steps.back().index)
      return Fail(where + "column 'frame': " + std::to_string(step.index) +
                      " does not follow frame " + std::to_string(t.steps.back().index) +
                      " of video '" + t.video + "'",
                  error);
    t.steps.push_back(step);
  }
  if (tracks.empty()) return Fail(path + ": no rows", error);
  *out = std::move(tracks);
  return true;
}

}  // namespace wc
