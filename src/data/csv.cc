// The WristCompass sequence CSV (shared/spec/wristcompass-csv.md): a buffered
// RFC 4180 reader that validates every field, and an atomic writer.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <limits>
#include <string_view>
#include <unordered_map>

#include "wristcompass/internal/atomic_file.h"
#include "data/csv_field.h"
#include "data/file_names.h"
#include "wristcompass/csv.h"
#include "wristcompass/sequence.h"

namespace wc {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kQuatNames[4] = {"qw", "qx", "qy", "qz"};
constexpr const char* kHandNames[2] = {"right", "left"};

std::string JointColumn(int hand, int joint, int axis) {
  std::string s(1, hand == 0 ? 'r' : 'l');
  s += std::to_string(joint);
  s += '_';
  s += "xyz"[axis];
  return s;
}

// All 126 joint column names -> (hand, joint, axis).
const std::unordered_map<std::string, int>& JointColumns() {
  static const std::unordered_map<std::string, int> map = [] {
    std::unordered_map<std::string, int> m;
    for (int h = 0; h < 2; ++h)
      for (int j = 0; j < kJointsPerHand; ++j)
        for (int a = 0; a < 3; ++a) m[JointColumn(h, j, a)] = (h * kJointsPerHand + j) * 3 + a;
    return m;
  }();
  return map;
}

std::string Quoted(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (static_cast<unsigned char>(c) < 0x20 && c != '\t') {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned char>(c));
      out += buf;
    } else {
      out += c;
    }
  }
  return "'" + out + "'";
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

enum class Num { kOk, kMissing, kBad, kInfinite, kOutOfRange };

// A decimal number; empty and nan are "missing".
Num ParseNumber(std::string_view s, double* v) {
  s = Trim(s);
  if (s.empty()) return Num::kMissing;
  if (s.front() == '+') s.remove_prefix(1);
  const char* end = s.data() + s.size();
  const auto [p, ec] = std::from_chars(s.data(), end, *v);
  if (ec == std::errc::result_out_of_range && p == end) return Num::kOutOfRange;
  if (ec != std::errc() || p != end) return Num::kBad;
  if (std::isnan(*v)) return Num::kMissing;
  if (std::isinf(*v)) return Num::kInfinite;
  return Num::kOk;
}

const char* NumProblem(Num n) {
  switch (n) {
    case Num::kBad:
      return "not a number";
    case Num::kInfinite:
      return "not finite";
    case Num::kOutOfRange:
      return "out of range";
    default:
      return "missing";
  }
}

// Splits a buffer into RFC 4180 records. Fields are views into the buffer, or
// into `scratch_` for quoted fields with doubled quotes.
class CsvCursor {
 public:
  enum Status { kRecord, kEnd, kError };
  explicit CsvCursor(std::string_view text) : text_(text) {
    if (text_.size() >= 3 && std::memcmp(text_.data(), "\xEF\xBB\xBF", 3) == 0) pos_ = 3;
  }

  // Line (1-based) on which the last record started.
  long line() const { return record_line_; }

  Status Next(std::vector<std::string_view>* fields, std::string* what) {
    fields->clear();
    scratch_.clear();
    if (pos_ >= text_.size()) return kEnd;
    record_line_ = line_;
    const size_t n = text_.size();
    const char* t = text_.data();
    while (true) {
      if (pos_ < n && t[pos_] == '"') {
        size_t start = ++pos_;
        bool escaped = false;
        size_t end;
        while (true) {
          const void* q = std::memchr(t + pos_, '"', n - pos_);
          if (!q) {
            *what = "unterminated quoted field";
            return kError;
          }
          const size_t qi = static_cast<const char*>(q) - t;
          for (size_t i = pos_; i < qi; ++i) line_ += t[i] == '\n';
          if (qi + 1 < n && t[qi + 1] == '"') {
            escaped = true;
            pos_ = qi + 2;
            continue;
          }
          end = qi;
          pos_ = qi + 1;
          break;
        }
        std::string_view raw(t + start, end - start);
        if (escaped) {
          std::string& s = scratch_.emplace_back();
          s.reserve(raw.size());
          for (size_t i = 0; i < raw.size(); ++i) {
            s += raw[i];
            if (raw[i] == '"') ++i;  // "" -> "
          }
          fields->push_back(s);
        } else {
          fields->push_back(raw);
        }
        if (pos_ < n && t[pos_] != ',' && t[pos_] != '\n' && t[pos_] != '\r') {
          *what = "text after the closing quote of field " + std::to_string(fields->size());
          return kError;
        }
      } else {
        const size_t start = pos_;
        while (pos_ < n && t[pos_] != ',' && t[pos_] != '\n' && t[pos_] != '\r') ++pos_;
        fields->emplace_back(t + start, pos_ - start);
      }
      if (pos_ >= n) return kRecord;
      if (t[pos_] == ',') {
        ++pos_;
        continue;
      }
      // End of record: \n, \r\n or a lone \r.
      if (t[pos_] == '\r') ++pos_;
      if (pos_ < n && t[pos_] == '\n') ++pos_;
      ++line_;
      return kRecord;
    }
  }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  long line_ = 1, record_line_ = 1;
  std::deque<std::string> scratch_;
};

// A whole input file in memory: mapped when it is a regular file, read
// otherwise (pipes, devices).
class FileText {
 public:
  ~FileText() {
    if (map_) ::munmap(map_, size_);
  }
  bool Open(const std::string& path, std::string* error) {
    const int fd = ::open(path.c_str(), O_RDONLY);
    if (fd < 0) {
      *error = path + ": cannot open (" + std::strerror(errno) + ")";
      return false;
    }
    struct stat st;
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
      void* p = ::mmap(nullptr, static_cast<size_t>(st.st_size), PROT_READ, MAP_PRIVATE, fd, 0);
      if (p != MAP_FAILED) {
        map_ = p;
        size_ = static_cast<size_t>(st.st_size);
        ::madvise(map_, size_, MADV_SEQUENTIAL);
        ::close(fd);
        return true;
      }
    }
    char buf[1 << 16];
    ssize_t got;
    while ((got = ::read(fd, buf, sizeof buf)) > 0) copy_.append(buf, static_cast<size_t>(got));
    const int read_errno = errno;
    ::close(fd);
    if (got < 0) {
      *error = path + ": read error (" + std::strerror(read_errno) + ")";
      return false;
    }
    return true;
  }
  std::string_view view() const {
    return map_ ? std::string_view(static_cast<const char*>(map_), size_) : std::string_view(copy_);
  }

 private:
  void* map_ = nullptr;
  size_t size_ = 0;
  std::string copy_;
};

// Where each known column sits in a row (-1: absent).
struct Layout {
  int video = -1, frame = -1, time = -1, subject = -1, activity = -1;
  int joint[2][kJointsPerHand][3];
  int quat[4] = {-1, -1, -1, -1};
  std::vector<int> extras;  // field index of each extra column
  bool wrists_only = false;
  bool no_hands = false;  // rotations only (e.g. `run`'s output): no joint column at all
  size_t num_fields = 0;
};

bool ParseHeader(const std::string& path, const std::vector<std::string_view>& header, Layout* L,
                 std::vector<std::string>* extra_names, std::vector<std::string>* names,
                 std::string* error) {
  std::memset(L->joint, -1, sizeof L->joint);
  L->num_fields = header.size();
  std::unordered_map<std::string, int> seen;
  bool any_finger = false, any_joint = false;
  for (size_t i = 0; i < header.size(); ++i) {
    const std::string name(Trim(header[i]));
    names->push_back(name);
    if (name.empty()) {
      *error = path + ":1: header field " + std::to_string(i + 1) + " is empty";
      return false;
    }
    if (!seen.emplace(name, static_cast<int>(i)).second) {
      *error = path + ":1: column '" + name + "': appears twice in the header";
      return false;
    }
    const int idx = static_cast<int>(i);
    if (name == "video")
      L->video = idx;
    else if (name == "frame")
      L->frame = idx;
    else if (name == "time")
      L->time = idx;
    else if (name == "subject")
      L->subject = idx;
    else if (name == "activity")
      L->activity = idx;
    else if (name == "qw")
      L->quat[0] = idx;
    else if (name == "qx")
      L->quat[1] = idx;
    else if (name == "qy")
      L->quat[2] = idx;
    else if (name == "qz")
      L->quat[3] = idx;
    else {
      const auto it = JointColumns().find(name);
      if (it != JointColumns().end()) {
        const int code = it->second;
        const int a = code % 3, j = (code / 3) % kJointsPerHand, h = code / (3 * kJointsPerHand);
        L->joint[h][j][a] = idx;
        any_finger |= j > 0;
        any_joint = true;
      } else {
        L->extras.push_back(idx);
        extra_names->push_back(name);
      }
    }
  }
  auto missing = [&](const std::string& col, const std::string& why) {
    *error = path + ":1: column '" + col + "': missing from the header" + why;
    return false;
  };
  if (L->frame < 0) return missing("frame", "");
  if (L->time < 0) return missing("time", "");
  L->wrists_only = !any_finger;
  const int nq = (L->quat[0] >= 0) + (L->quat[1] >= 0) + (L->quat[2] >= 0) + (L->quat[3] >= 0);
  L->no_hands = !any_joint && nq == 4;
  const int joints = L->no_hands ? 0 : L->wrists_only ? 1 : kJointsPerHand;
  for (int h = 0; h < 2; ++h)
    for (int j = 0; j < joints; ++j)
      for (int a = 0; a < 3; ++a)
        if (L->joint[h][j][a] < 0)
          return missing(JointColumn(h, j, a),
                         j > 0 || !L->wrists_only
                             ? " (a file with finger joints needs all 126 joint columns)"
                             : "");
  if (nq > 0 && nq < 4)
    for (int c = 0; c < 4; ++c)
      if (L->quat[c] < 0) return missing(kQuatNames[c], " (ground truth needs all of qw,qx,qy,qz)");
  return true;
}

struct VideoState {
  int64_t last_frame = 0;
  long first_line = 0, last_line = 0;
};

// The data rows of one file into a Dataset, one row at a time; every error
// names the file, the line and the column.
class RowReader {
 public:
  RowReader(const std::string& path, const Layout& layout, const std::vector<std::string>& names,
            std::unordered_map<std::string, size_t> rows_of_video, Dataset* data,
            std::string* error)
      : path_(path),
        L_(layout),
        names_(names),
        rows_of_video_(std::move(rows_of_video)),
        joints_(layout.no_hands      ? 0
                : layout.wrists_only ? 1
                                     : kJointsPerHand),
        per_hand_(joints_ * 3),
        stem_(FileStem(path)),
        data_(data),
        error_(error) {}

  // One record read at `line` (a blank line is skipped).
  bool Read(const std::vector<std::string_view>& fields, long line) {
    fields_ = &fields;
    line_ = line;
    if (fields.size() == 1 && fields[0].empty()) return true;  // blank line
    bool inserted;
    Frame frame;
    if (!CheckFieldCount() || !FindVideo(&inserted) || !ReadActivity(&frame) ||
        !ReadFrameIndex(inserted, &frame) || !ReadTime(&frame) || !ReadHand(0, &frame.right) ||
        !ReadHand(1, &frame.left) || !ReadGroundTruth(&frame))
      return false;
    ReadExtras(&frame);
    data_->sequences[current_].frames.push_back(std::move(frame));
    return true;
  }

 private:
  std::string_view Field(int i) const { return (*fields_)[i]; }
  std::string Where() const { return path_ + ":" + std::to_string(line_) + ": "; }
  bool Fail(int field, const std::string& msg) const {
    *error_ = Where() + "column '" + names_[field] + "': " + msg;
    return false;
  }
  bool FailNumber(int field, Num n) const {
    return Fail(field, std::string(NumProblem(n)) + ": " + Quoted(Field(field)));
  }

  bool CheckFieldCount() const {
    const size_t n = fields_->size();
    if (n == L_.num_fields) return true;
    if (n < L_.num_fields)
      return Fail(static_cast<int>(n), "missing: the row has " + std::to_string(n) +
                                           " fields, the header " + std::to_string(L_.num_fields));
    *error_ = Where() + "the row has " + std::to_string(n) + " fields, the header " +
              std::to_string(L_.num_fields);
    return false;
  }

  // The row's video (a new Sequence on its first row), with its subject.
  bool FindVideo(bool* inserted) {
    if (L_.video >= 0) {
      video_.assign(Field(L_.video));
      if (video_.empty()) return Fail(L_.video, "empty video id");
    } else {
      video_ = stem_;
    }
    auto it = video_index_.find(video_);
    *inserted = it == video_index_.end();
    if (*inserted) {
      it = video_index_.emplace(video_, static_cast<int>(data_->sequences.size())).first;
      Sequence seq;
      seq.video = video_;
      seq.frames.reserve(rows_of_video_[video_]);
      if (L_.subject >= 0) seq.subject.assign(Field(L_.subject));
      if (L_.activity >= 0) seq.activity.assign(Field(L_.activity));
      data_->sequences.push_back(std::move(seq));
      states_.push_back({0, line_, line_});
    }
    current_ = it->second;
    const Sequence& seq = data_->sequences[current_];
    if (!*inserted && L_.subject >= 0 && Field(L_.subject) != seq.subject)
      return Fail(L_.subject, Quoted(Field(L_.subject)) + " differs from " + Quoted(seq.subject) +
                                  " given for video " + Quoted(video_) + " on line " +
                                  std::to_string(states_[current_].first_line));
    return true;
  }

  bool ReadActivity(Frame* frame) const {
    if (L_.activity >= 0 && Field(L_.activity) != data_->sequences[current_].activity)
      frame->activity.emplace(Field(L_.activity));
    return true;
  }

  // An integer (an integral float such as 12.0 is accepted), increasing
  // strictly within the video.
  bool ReadFrameIndex(bool inserted, Frame* frame) {
    const std::string_view s = Trim(Field(L_.frame));
    const char* end = s.data() + s.size();
    int64_t index = 0;
    const auto [p, ec] = std::from_chars(s.data(), end, index);
    if (ec != std::errc() || p != end) {
      double d;
      const Num n = ParseNumber(s, &d);
      if (n == Num::kMissing) return Fail(L_.frame, "empty or nan (a frame index is required)");
      if (n != Num::kOk || d != std::floor(d) || std::abs(d) > 9e15)
        return Fail(L_.frame, "not an integer: " + Quoted(s));
      index = static_cast<int64_t>(d);
    }
    VideoState& state = states_[current_];
    if (!inserted && index <= state.last_frame)
      return Fail(L_.frame, "frame " + std::to_string(index) + " of video " + Quoted(video_) +
                                (index == state.last_frame ? " repeats" : " decreases from") +
                                " frame " + std::to_string(state.last_frame) + " on line " +
                                std::to_string(state.last_line) +
                                " (frame indices must increase strictly within a video)");
    frame->index = index;
    state.last_frame = index;
    state.last_line = line_;
    return true;
  }

  bool ReadTime(Frame* frame) const {
    const Num n = ParseNumber(Field(L_.time), &frame->time);
    if (n == Num::kMissing) return Fail(L_.time, "empty or nan (a time is required)");
    if (n != Num::kOk) return FailNumber(L_.time, n);
    return true;
  }

  // All of a hand's columns given, or none of them.
  bool ReadHand(int h, Hand* hand) const {
    int filled = 0, first_filled = -1, first_missing = -1;
    for (int j = 0; j < joints_; ++j) {
      for (int a = 0; a < 3; ++a) {
        const int field = L_.joint[h][j][a];
        double v;
        const Num n = ParseNumber(Field(field), &v);
        if (n == Num::kOk) {
          hand->joints[j][a] = v;
          ++filled;
          if (first_filled < 0) first_filled = field;
        } else if (n == Num::kMissing) {
          hand->joints[j][a] = kNaN;
          if (first_missing < 0) first_missing = field;
        } else {
          return FailNumber(field, n);
        }
      }
    }
    for (int j = joints_; j < kJointsPerHand; ++j) hand->joints[j].setConstant(kNaN);
    if (filled > 0 && filled < per_hand_)
      return Fail(first_missing,
                  std::string(kHandNames[h]) + " hand partially given: empty here but column '" +
                      names_[first_filled] + "' has a value (a missing hand is empty in all " +
                      std::to_string(per_hand_) + " of its columns)");
    hand->present = per_hand_ > 0 && filled == per_hand_;
    if (!hand->present)
      for (Vec3& p : hand->joints) p.setConstant(kNaN);
    return true;
  }

  // All four of qw..qz, or none; a unit quaternion.
  bool ReadGroundTruth(Frame* frame) const {
    if (L_.quat[0] < 0) return true;
    double q[4];
    int filled = 0, first_filled = -1, first_missing = -1;
    for (int c = 0; c < 4; ++c) {
      const int field = L_.quat[c];
      const Num n = ParseNumber(Field(field), &q[c]);
      if (n == Num::kOk) {
        ++filled;
        if (first_filled < 0) first_filled = field;
      } else if (n == Num::kMissing) {
        if (first_missing < 0) first_missing = field;
      } else {
        return FailNumber(field, n);
      }
    }
    if (filled > 0 && filled < 4)
      return Fail(first_missing, "ground truth partially given: empty here but column '" +
                                     names_[first_filled] +
                                     "' has a value (give all of qw,qx,qy,qz or none)");
    if (filled < 4) return true;
    const QuatWxyz quat{q[0], q[1], q[2], q[3]};
    if (!IsUnitQuat(quat, 1e-3)) {
      char buf[160];
      std::snprintf(
          buf, sizeof buf,
          "quaternion (qw,qx,qy,qz) = (%.6g, %.6g, %.6g, %.6g) has norm %.6g, not 1 within 1e-3",
          q[0], q[1], q[2], q[3], std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]));
      return Fail(L_.quat[0], buf);
    }
    frame->world_R_cam = QuatToMatrix(quat);
    return true;
  }

  void ReadExtras(Frame* frame) const {
    if (L_.extras.empty()) return;
    frame->extras.reserve(L_.extras.size());
    for (int field : L_.extras) frame->extras.emplace_back(Field(field));
  }

  const std::string& path_;
  const Layout& L_;
  const std::vector<std::string>& names_;
  std::unordered_map<std::string, size_t> rows_of_video_;
  const int joints_, per_hand_;
  const std::string stem_;
  Dataset* data_;
  std::string* error_;
  std::unordered_map<std::string, int> video_index_;
  std::vector<VideoState> states_;
  const std::vector<std::string_view>* fields_ = nullptr;
  long line_ = 0;
  std::string video_;
  int current_ = 0;  // the row's sequence in data_
};

// Each video's rows, counted in a first pass so that its frames are allocated
// once (a Frame is about 1 kB; regrowing the vectors dominated the time).
std::unordered_map<std::string, size_t> CountRows(std::string_view text, const Layout& L,
                                                  const std::string& stem) {
  std::unordered_map<std::string, size_t> rows_of_video;
  std::vector<std::string_view> fields;
  CsvCursor counter(text);
  std::string what_ignored;
  counter.Next(&fields, &what_ignored);
  std::string id = stem;
  while (counter.Next(&fields, &what_ignored) == CsvCursor::kRecord) {
    if (fields.size() != L.num_fields) continue;
    if (L.video >= 0) id.assign(fields[L.video]);
    ++rows_of_video[id];
  }
  return rows_of_video;
}

// The header record: the layout of the columns and their names.
bool ReadHeader(const std::string& path, CsvCursor* cursor, Layout* L, Dataset* data,
                std::vector<std::string>* names, std::string* error) {
  std::vector<std::string_view> fields;
  std::string what;
  const CsvCursor::Status st = cursor->Next(&fields, &what);
  if (st == CsvCursor::kError) {
    *error = path + ":" + std::to_string(cursor->line()) + ": " + what;
    return false;
  }
  if (st == CsvCursor::kEnd || (fields.size() == 1 && Trim(fields[0]).empty())) {
    *error = path + ": empty file (no header)";
    return false;
  }
  if (!ParseHeader(path, fields, L, &data->extra_columns, names, error)) return false;
  data->wrists_only = L->wrists_only;
  return true;
}

}  // namespace

bool ReadSequenceCsv(const std::string& path, Dataset* out, std::string* error) {
  FileText file;
  if (!file.Open(path, error)) return false;
  const std::string_view text = file.view();
  CsvCursor cursor(text);
  Dataset data;
  Layout L;
  std::vector<std::string> names;
  if (!ReadHeader(path, &cursor, &L, &data, &names, error)) return false;
  RowReader rows(path, L, names, CountRows(text, L, FileStem(path)), &data, error);
  std::vector<std::string_view> fields;
  std::string what;
  CsvCursor::Status st;
  while ((st = cursor.Next(&fields, &what)) == CsvCursor::kRecord)
    if (!rows.Read(fields, cursor.line())) return false;
  if (st == CsvCursor::kError) {
    *error = path + ":" + std::to_string(cursor.line()) + ": " + what;
    return false;
  }
  if (data.sequences.empty()) {
    *error = path + ": no frames (the file has a header but no rows)";
    return false;
  }
  *out = std::move(data);
  return true;
}

namespace {

bool NeedsQuotes(std::string_view s) {
  if (s.empty()) return false;
  if (s.front() == ' ' || s.back() == ' ' || s.front() == '\t' || s.back() == '\t') return true;
  return s.find_first_of(",\"\r\n") != std::string_view::npos;
}

}  // namespace

void AppendCsvField(std::string* out, std::string_view s) {
  if (!NeedsQuotes(s)) {
    out->append(s);
    return;
  }
  out->push_back('"');
  for (char c : s) {
    if (c == '"') out->push_back('"');
    out->push_back(c);
  }
  out->push_back('"');
}

namespace {

// 10 significant digits (as %.10g), locale-independent; NaN -> empty field.
void AppendNumber(std::string* out, double v) {
  if (!std::isfinite(v)) return;
  char buf[32];
  const auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 10);
  out->append(buf, p);
}

void AppendInt(std::string* out, int64_t v) {
  char buf[24];
  const auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, p);
}

}  // namespace

bool WriteSequenceCsv(const std::string& path, const Dataset& data, const CsvWriteOptions& options,
                      std::string* error) {
  std::string why;
  if (!data.IsValid(&why)) {
    *error = path + ": not written: " + why;
    return false;
  }
  const size_t num_frames = data.NumFrames();
  const int joints = data.wrists_only ? 1 : kJointsPerHand;
  std::vector<std::string> header = {"video", "frame", "time", "subject", "activity"};
  for (int h = 0; h < 2; ++h)
    for (int j = 0; j < joints; ++j)
      for (int a = 0; a < 3; ++a) header.push_back(JointColumn(h, j, a));
  if (options.write_ground_truth)
    for (const char* q : kQuatNames) header.push_back(q);
  if (options.write_extras)
    for (const std::string& e : data.extra_columns) header.push_back(e);
  for (const auto& [name, values] : options.appended) {
    if (values.size() != num_frames) {
      *error = path + ": not written: appended column '" + name + "' has " +
               std::to_string(values.size()) + " values for " + std::to_string(num_frames) +
               " frames";
      return false;
    }
    header.push_back(name);
  }
  {
    std::unordered_map<std::string, int> seen;
    for (const std::string& h : header) {
      if (h.empty() || !seen.emplace(h, 0).second) {
        *error = path + ": not written: column '" + h + "' is empty or appears twice";
        return false;
      }
    }
  }
  AtomicFile file(path);
  std::string buf;
  buf.reserve(1 << 20);
  for (size_t i = 0; i < header.size(); ++i) {
    if (i) buf.push_back(',');
    AppendCsvField(&buf, header[i]);
  }
  buf.push_back('\n');
  size_t row = 0;
  for (const Sequence& seq : data.sequences) {
    for (const Frame& f : seq.frames) {
      AppendCsvField(&buf, seq.video);
      buf.push_back(',');
      AppendInt(&buf, f.index);
      buf.push_back(',');
      AppendNumber(&buf, f.time);
      buf.push_back(',');
      AppendCsvField(&buf, seq.subject);
      buf.push_back(',');
      AppendCsvField(&buf, seq.ActivityOf(f));
      for (const Hand* hand : {&f.right, &f.left}) {
        for (int j = 0; j < joints; ++j) {
          for (int a = 0; a < 3; ++a) {
            buf.push_back(',');
            if (hand->present) AppendNumber(&buf, hand->joints[j][a]);
          }
        }
      }
      if (options.write_ground_truth) {
        if (f.world_R_cam) {
          const QuatWxyz q = MatrixToQuat(*f.world_R_cam);
          for (double c : {q.w, q.x, q.y, q.z}) {
            buf.push_back(',');
            AppendNumber(&buf, c);
          }
        } else {
          buf.append(",,,,");
        }
      }
      if (options.write_extras) {
        for (const std::string& e : f.extras) {
          buf.push_back(',');
          AppendCsvField(&buf, e);
        }
      }
      for (const auto& column : options.appended) {
        buf.push_back(',');
        AppendNumber(&buf, column.second[row]);
      }
      buf.push_back('\n');
      ++row;
      if (buf.size() > (1 << 20) - 4096) {
        file.stream().write(buf.data(), static_cast<std::streamsize>(buf.size()));
        buf.clear();
      }
    }
  }
  file.stream().write(buf.data(), static_cast<std::streamsize>(buf.size()));
  return file.Commit(error);
}

}  // namespace wc
