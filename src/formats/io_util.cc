// Parsing helpers shared by the format readers (see io_util.h).
#include "formats/io_util.h"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace wc::formats {

bool ReadTextFile(const std::string& path, std::string* text, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open (" + std::strerror(errno) + ")";
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  *text = ss.str();
  return true;
}

std::vector<std::string> SplitCsvLine(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

static std::string Trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

bool ParseDouble(const std::string& s, double* v) {
  const std::string t = Trim(s);
  if (t.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double d = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || errno == ERANGE) return false;
  *v = d;
  return true;
}

bool ParseInt64(const std::string& s, int64_t* v) {
  const std::string t = Trim(s);
  if (t.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long long d = std::strtoll(t.c_str(), &end, 10);
  if (end != t.c_str() + t.size() || errno == ERANGE) return false;
  *v = d;
  return true;
}

bool CsvTable::Load(const std::string& path, char sep, std::string* error) {
  path_ = path;
  columns_.clear();
  rows_.clear();
  lines_.clear();
  std::string text;
  if (!ReadTextFile(path, &text, error)) return false;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  size_t width = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (Trim(line).empty()) continue;
    std::vector<std::string> cells = SplitCsvLine(line, sep);
    if (!have_header) {
      for (size_t i = 0; i < cells.size(); ++i) {
        const std::string name = Trim(cells[i]);
        if (columns_.count(name)) {
          *error = path + ":" + std::to_string(number) + ": column '" + name +
                   "' appears twice in the header";
          return false;
        }
        columns_[name] = static_cast<int>(i);
      }
      width = cells.size();
      have_header = true;
      continue;
    }
    if (cells.size() != width) {
      *error = path + ":" + std::to_string(number) + ": " + std::to_string(cells.size()) +
               " fields, the header has " + std::to_string(width);
      return false;
    }
    rows_.push_back(std::move(cells));
    lines_.push_back(number);
  }
  if (!have_header) {
    *error = path + ": empty file (no header line)";
    return false;
  }
  return true;
}

int CsvTable::Column(const std::string& name) const {
  auto it = columns_.find(name);
  return it == columns_.end() ? -1 : it->second;
}

bool CsvTable::Require(const std::vector<std::string>& names, std::string* error) const {
  for (const auto& n : names) {
    if (!Has(n)) {
      *error = path_ + ":1: missing column '" + n + "'";
      return false;
    }
  }
  return true;
}

std::string CsvTable::Where(size_t row, const std::string& column) const {
  return path_ + ":" + std::to_string(lines_[row]) + ": column " + column;
}

bool CsvTable::Number(size_t row, const std::string& name, double* v, std::string* error) const {
  const int c = Column(name);
  if (c < 0) {
    *error = path_ + ":1: missing column '" + name + "'";
    return false;
  }
  if (!ParseDouble(rows_[row][c], v) || !std::isfinite(*v)) {
    *error = Where(row, name) + ": '" + rows_[row][c] + "' is not a finite number";
    return false;
  }
  return true;
}

bool CsvTable::Integer(size_t row, const std::string& name, int64_t* v, std::string* error) const {
  const int c = Column(name);
  if (c < 0) {
    *error = path_ + ":1: missing column '" + name + "'";
    return false;
  }
  if (!ParseInt64(rows_[row][c], v)) {
    *error = Where(row, name) + ": '" + rows_[row][c] + "' is not an integer";
    return false;
  }
  return true;
}

bool ParseJsonText(const std::string& text, const std::string& where, Json* out,
                   std::string* error) {
  try {
    *out = Json::parse(text);
  } catch (const Json::parse_error& e) {
    *error = where + ": invalid JSON at byte " + std::to_string(e.byte);
    return false;
  } catch (const Json::exception& e) {  // e.g. a number out of range
    *error = where + ": invalid JSON (" + e.what() + ")";
    return false;
  }
  return true;
}

bool ParseJsonFile(const std::string& path, Json* out, std::string* error) {
  std::string text;
  if (!ReadTextFile(path, &text, error)) return false;
  return ParseJsonText(text, path, out, error);
}

bool ForEachJsonLine(const std::string& path,
                     const std::function<bool(const Json&, const std::string&)>& fn,
                     std::string* error) {
  std::string text;
  if (!ReadTextFile(path, &text, error)) return false;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = path + ":" + std::to_string(number);
    Json record;
    if (!ParseJsonText(line, where, &record, error) || !fn(record, where)) return false;
  }
  return true;
}

bool JsonInteger(const Json& j, const std::string& key, const std::string& where, int64_t* v,
                 std::string* error) {
  const Json* child = nullptr;
  if (!JsonChild(j, key, where, &child, error)) return false;
  if (!child->is_number_integer()) {
    *error = where + ": " + key + ": expected an integer";
    return false;
  }
  *v = child->get<int64_t>();
  return true;
}

bool JsonNumber(const Json& j, const std::string& where, double* v, std::string* error) {
  if (!j.is_number()) {
    *error = where + ": expected a number, found " + std::string(j.type_name());
    return false;
  }
  *v = j.get<double>();
  if (!std::isfinite(*v)) {
    *error = where + ": not a finite number";
    return false;
  }
  return true;
}

bool JsonNumbers(const Json& j, int n, const std::string& where, std::vector<double>* v,
                 std::string* error) {
  if (!j.is_array() || (n >= 0 && j.size() != static_cast<size_t>(n))) {
    *error = where + ": expected an array of " +
             (n >= 0 ? std::to_string(n) + " " : std::string()) + "numbers";
    return false;
  }
  v->resize(j.size());
  for (size_t i = 0; i < j.size(); ++i) {
    if (!JsonNumber(j[i], where + "[" + std::to_string(i) + "]", &(*v)[i], error)) return false;
  }
  return true;
}

bool JsonChild(const Json& j, const std::string& key, const std::string& where, const Json** child,
               std::string* error) {
  if (!j.is_object() || !j.contains(key)) {
    *error = where + ": missing field '" + key + "'";
    return false;
  }
  *child = &j[key];
  return true;
}

bool ReadNpy(const std::string& path, NpyArray* out, std::string* error) {
  std::string bytes;
  if (!ReadTextFile(path, &bytes, error)) return false;
  if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0) {
    *error = path + ": not a .npy file (bad magic)";
    return false;
  }
  const int major = static_cast<unsigned char>(bytes[6]);
  size_t header_len = 0, offset = 0;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
    offset = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) {
      *error = path + ": truncated .npy header";
      return false;
    }
    header_len = 0;
    for (int i = 0; i < 4; ++i)
      header_len |= static_cast<size_t>(static_cast<unsigned char>(bytes[8 + i])) << (8 * i);
    offset = 12;
  } else {
    *error = path + ": unsupported .npy version " + std::to_string(major);
    return false;
  }
  if (bytes.size() < offset + header_len) {
    *error = path + ": truncated .npy header";
    return false;
  }
  const std::string header = bytes.substr(offset, header_len);
  auto field = [&](const std::string& key) -> std::string {
    const size_t k = header.find("'" + key + "'");
    if (k == std::string::npos) return "";
    size_t b = header.find(':', k);
    if (b == std::string::npos) return "";
    ++b;
    while (b < header.size() && header[b] == ' ') ++b;
    size_t e = b;
    if (header[b] == '(') {
      e = header.find(')', b);
      return e == std::string::npos ? "" : header.substr(b, e - b + 1);
    }
    while (e < header.size() && header[e] != ',' && header[e] != '}') ++e;
    return Trim(header.substr(b, e - b));
  };
  const std::string descr = field("descr");
  const std::string fortran = field("fortran_order");
  const std::string shape = field("shape");
  int item = 0;
  if (descr == "'<f8'" || descr == "'f8'") {
    item = 8;
  } else if (descr == "'<f4'" || descr == "'f4'") {
    item = 4;
  } else {
    *error = path + ": header field 'descr': unsupported dtype " + descr +
             " (need little-endian float32 or float64)";
    return false;
  }
  if (fortran != "False") {
    *error = path + ": header field 'fortran_order': only C order is supported";
    return false;
  }
  if (shape.size() < 2) {
    *error = path + ": header field 'shape' missing";
    return false;
  }
  if (shape.front() != '(' || shape.back() != ')') {
    *error = path + ": header field 'shape': not a tuple: " + shape;
    return false;
  }
  out->shape.clear();
  // Every dimension, and their product, at most what the file can hold.
  const size_t data_at = offset + header_len;
  const int64_t capacity = static_cast<int64_t>((bytes.size() - data_at) / item);
  int64_t count = 1;
  std::string num;
  for (char c : shape.substr(1)) {
    if (std::isdigit(static_cast<unsigned char>(c))) {
      num += c;
    } else if (!num.empty()) {
      const int64_t dim = num.size() <= 12 ? std::stoll(num) : capacity + 1;
      if (dim > capacity || (dim > 0 && count > capacity / dim)) {
        *error = path + ": data truncated (shape " + shape + " needs more values than the " +
                 std::to_string(capacity) + " the file holds)";
        return false;
      }
      out->shape.push_back(dim);
      count *= dim;
      num.clear();
    }
  }
  if (count > capacity) {  // e.g. shape () is one value
    *error = path + ": data truncated (" + std::to_string(count) +
             " values expected, the file holds " + std::to_string(capacity) + ")";
    return false;
  }
  out->data.resize(count);
  for (int64_t i = 0; i < count; ++i) {
    const char* p = bytes.data() + data_at + i * item;
    if (item == 8) {
      double d;
      std::memcpy(&d, p, 8);
      out->data[i] = d;
    } else {
      float f;
      std::memcpy(&f, p, 4);
      out->data[i] = f;
    }
  }
  return true;
}

bool QuatFromFile(double w, double x, double y, double z, const std::string& where, Mat3* R,
                  std::string* error) {
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  if (!std::isfinite(n) || std::abs(n - 1.0) > 1e-2) {
    *error = where + ": quaternion norm " + FormatDouble(n) + " is not 1";
    return false;
  }
  *R = QuatToMatrix(QuatWxyz{w, x, y, z});
  return true;
}

std::string BaseName(const std::string& path) {
  std::string p = path;
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  const size_t s = p.find_last_of('/');
  return s == std::string::npos ? p : p.substr(s + 1);
}

std::string ParentName(const std::string& path, int levels) {
  std::string p = path;
  for (int i = 0; i < levels; ++i) {
    while (p.size() > 1 && p.back() == '/') p.pop_back();
    const size_t s = p.find_last_of('/');
    if (s == std::string::npos) return "";
    p = p.substr(0, s);
  }
  return BaseName(p);
}

bool IsDirectory(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool IsRegularFile(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::vector<std::string> ListFiles(const std::string& dir, const std::string& suffix) {
  std::vector<std::string> out;
  DIR* d = ::opendir(dir.c_str());
  if (!d) return out;
  while (dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() >= suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0 &&
        IsRegularFile(JoinPath(dir, name)))
      out.push_back(JoinPath(dir, name));
  }
  ::closedir(d);
  std::sort(out.begin(), out.end());
  return out;
}

std::string JoinPath(const std::string& a, const std::string& b) {
  if (a.empty()) return b;
  return a.back() == '/' ? a + b : a + "/" + b;
}

std::string FormatDouble(double v) {
  char buf[40];
  for (int prec = 9; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

}  // namespace wc::formats
