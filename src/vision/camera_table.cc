// Camera tables: one pinhole camera per video, read from a CSV, checked, and
// looked up by video id for each input of a command.
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "wristcompass/vision.h"

namespace wc {
namespace {

constexpr std::array<const char*, 7> kColumns = {"video", "fx",    "fy",    "cx",
                                                 "cy",    "width", "height"};
constexpr const char* kHeader = "video,fx,fy,cx,cy,width,height";

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

// One CSV line into fields (RFC 4180 quotes, on one line), each trimmed of
// the spaces around it. False on an unterminated quote or text after one.
bool SplitCsvLine(const std::string& line, std::vector<std::string>* fields, std::string* why) {
  fields->clear();
  size_t i = 0;
  while (true) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::string field;
    if (i < line.size() && line[i] == '"') {
      ++i;
      while (true) {
        if (i >= line.size()) return (*why = "a quote is not closed", false);
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        field += line[i++];
      }
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
      if (i < line.size() && line[i] != ',') return (*why = "text after a quoted field", false);
    } else {
      const size_t end = line.find(',', i);
      field = Trim(line.substr(i, end == std::string::npos ? std::string::npos : end - i));
      i = end == std::string::npos ? line.size() : end;
    }
    fields->push_back(std::move(field));
    if (i >= line.size()) return true;
    ++i;  // the comma
  }
}

bool ParseReal(const std::string& text, double* v) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *v = std::strtod(text.c_str(), &end);
  return *end == '\0' && errno != ERANGE && std::isfinite(*v);
}

bool ParsePixels(const std::string& text, int* v) {
  if (text.empty() || text.find_first_not_of("+0123456789") != std::string::npos) return false;
  char* end = nullptr;
  errno = 0;
  const long x = std::strtol(text.c_str(), &end, 10);
  if (*end != '\0' || errno == ERANGE || x > 1000000) return false;
  *v = static_cast<int>(x);
  return true;
}

std::string Number(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

}  // namespace

bool CameraTable::IsValid(std::string* error) const {
  std::unordered_map<std::string, int> first;  // video -> its line
  for (const CameraTableRow& r : rows) {
    const std::string where = path + ":" + std::to_string(r.line) + ": ";
    const auto fail = [&](const std::string& what) { return (*error = where + what, false); };
    if (r.video.empty()) return fail("the video is empty");
    const auto [it, fresh] = first.emplace(r.video, r.line);
    if (!fresh)
      return fail("video '" + r.video + "' again (its row is line " + std::to_string(it->second) +
                  ")");
    const Intrinsics& k = r.intrinsics;
    for (const auto& [name, f] : {std::pair<const char*, double>{"fx", k.fx}, {"fy", k.fy}})
      if (!(std::isfinite(f) && f > 0))
        return fail(std::string(name) + " must be positive, got " + Number(f));
    if (r.width < 1 || r.height < 1)
      return fail("width and height must be at least 1 pixel, got " + std::to_string(r.width) +
                  "x" + std::to_string(r.height));
    if (!(std::isfinite(k.cx) && k.cx >= -0.5 && k.cx <= r.width - 0.5))
      return fail("cx " + Number(k.cx) + " is outside the " + std::to_string(r.width) +
                  " px wide image");
    if (!(std::isfinite(k.cy) && k.cy >= -0.5 && k.cy <= r.height - 0.5))
      return fail("cy " + Number(k.cy) + " is outside the " + std::to_string(r.height) +
                  " px high image");
    if (k.distortion != Distortion::kNone) return fail("a camera table has no lens distortion");
  }
  return true;
}

const CameraTableRow* CameraTable::Find(const std::string& input) const {
  const std::string id = VideoIdOf(input);
  for (const CameraTableRow& r : rows)
    if (r.video == id) return &r;
  return nullptr;
}

bool CameraTable::Lookup(const std::string& input, const CameraTableRow** row,
                         std::string* error) const {
  *row = Find(input);
  if (!*row) *error = path + ": no row for video '" + VideoIdOf(input) + "'";
  return *row != nullptr;
}

bool CameraTable::CheckFrameSize(const CameraTableRow& row, int width, int height,
                                 std::string* error) const {
  if (width == row.width && height == row.height) return true;
  *error = path + ":" + std::to_string(row.line) + ": video '" + row.video + "' has " +
           std::to_string(width) + "x" + std::to_string(height) + " frames, the row says " +
           std::to_string(row.width) + "x" + std::to_string(row.height);
  return false;
}

bool ReadCameraTable(const std::string& path, CameraTable* out, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open the camera table";
    return false;
  }
  CameraTable table;
  table.path = path;
  std::array<int, kColumns.size()> column;  // kColumns[c] is field column[c]
  size_t num_fields = 0;
  bool have_header = false;
  std::string line, why;
  std::vector<std::string> fields;
  for (int number = 1; std::getline(in, line); ++number) {
    if (number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 BOM
    if (Trim(line).empty()) continue;
    const std::string where = path + ":" + std::to_string(number) + ": ";
    if (!SplitCsvLine(line, &fields, &why)) {
      *error = where + why;
      return false;
    }
    if (!have_header) {
      for (size_t c = 0; c < kColumns.size(); ++c) {
        column[c] = -1;
        for (size_t f = 0; f < fields.size(); ++f) {
          if (fields[f] != kColumns[c]) continue;
          if (column[c] >= 0) {
            *error = where + "column '" + kColumns[c] + "' twice in the header";
            return false;
          }
          column[c] = static_cast<int>(f);
        }
        if (column[c] < 0) {
          *error =
              where + "the header has no column '" + kColumns[c] + "' (expected " + kHeader + ")";
          return false;
        }
      }
      num_fields = fields.size();
      have_header = true;
      continue;
    }
    if (fields.size() != num_fields) {
      *error = where + std::to_string(fields.size()) + " field(s), the header has " +
               std::to_string(num_fields);
      return false;
    }
    CameraTableRow row;
    row.line = number;
    row.video = fields[column[0]];
    double* reals[4] = {&row.intrinsics.fx, &row.intrinsics.fy, &row.intrinsics.cx,
                        &row.intrinsics.cy};
    for (int c = 1; c <= 4; ++c)
      if (!ParseReal(fields[column[c]], reals[c - 1])) {
        *error = where + kColumns[c] + ": '" + fields[column[c]] + "' is not a number";
        return false;
      }
    int* sizes[2] = {&row.width, &row.height};
    for (int c = 5; c <= 6; ++c)
      if (!ParsePixels(fields[column[c]], sizes[c - 5])) {
        *error =
            where + kColumns[c] + ": '" + fields[column[c]] + "' is not a whole number of pixels";
        return false;
      }
    table.rows.push_back(std::move(row));
  }
  if (in.bad()) {
    *error = path + ": cannot read the camera table";
    return false;
  }
  if (!have_header) {
    *error = path + ": empty (expected the header " + std::string(kHeader) + " and a row a video)";
    return false;
  }
  if (table.rows.empty()) {
    *error = path + ": no rows after the header";
    return false;
  }
  if (!table.IsValid(error)) return false;
  *out = std::move(table);
  return true;
}

bool ProbeFrameSize(const std::string& input, double image_fps, int* width, int* height,
                    std::string* error) {
  const auto reader = FrameReader::Open(input, image_fps, error);
  if (!reader) return false;
  *width = reader->info().width;
  *height = reader->info().height;
  return true;
}

bool CameraTableOptions(const CameraTable& table, const std::vector<std::string>& inputs,
                        const ExtractOptions& base, bool check_sizes,
                        std::vector<ExtractOptions>* out, std::string* error) {
  std::vector<const CameraTableRow*> rows(inputs.size());
  size_t missing = 0;
  std::string first_missing;
  for (size_t i = 0; i < inputs.size(); ++i) {
    std::string why;
    if (!table.Lookup(inputs[i], &rows[i], &why) && missing++ == 0) first_missing = why;
  }
  if (missing > 0) {
    *error = first_missing;
    if (missing > 1)
      *error += " (nor for " + std::to_string(missing - 1) + " more of the " +
                std::to_string(inputs.size()) + " inputs)";
    return false;
  }
  std::vector<ExtractOptions> options(inputs.size(), base);
  for (size_t i = 0; i < inputs.size(); ++i) {
    if (check_sizes) {
      int width = 0, height = 0;
      if (!ProbeFrameSize(inputs[i], base.image_fps, &width, &height, error) ||
          !table.CheckFrameSize(*rows[i], width, height, error))
        return false;
    }
    ExtractOptions& o = options[i];
    const Intrinsics& k = rows[i]->intrinsics;
    o.has_intrinsics = true;
    o.intrinsics.fx = k.fx;
    o.intrinsics.fy = k.fy;
    o.intrinsics.cx = k.cx;
    o.intrinsics.cy = k.cy;
    o.intrinsics_width = o.intrinsics_height = 0;  // the frames are the row's size
    o.valid_radius_px = 0;
    o.camera_fit = CameraFit();
  }
  *out = std::move(options);
  return true;
}

}  // namespace wc
