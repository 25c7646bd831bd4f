// Parsing helpers shared by the format readers: whole-file reads, CSV tables
// with named columns, JSON with error paths, NumPy .npy arrays, rigid poses.
// Every failure yields one line "file:line: column X: what" (or a JSON path).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "data/file_names.h"
#include "wristcompass/geometry.h"

namespace wc::formats {

bool ReadTextFile(const std::string& path, std::string* text, std::string* error);

// Splits one CSV record; double quotes protect separators ("" is a quote).
std::vector<std::string> SplitCsvLine(const std::string& line, char sep);
// Full-string numeric parses (surrounding blanks allowed); false otherwise.
bool ParseDouble(const std::string& s, double* v);
bool ParseInt64(const std::string& s, int64_t* v);

// A CSV file whose first non-empty line is the header.
class CsvTable {
 public:
  bool Load(const std::string& path, char sep, std::string* error);
  int Column(const std::string& name) const;  // -1 when absent
  bool Has(const std::string& name) const { return Column(name) >= 0; }
  // Fails naming the first missing column.
  bool Require(const std::vector<std::string>& names, std::string* error) const;
  size_t rows() const { return rows_.size(); }
  const std::string& Cell(size_t row, int col) const { return rows_[row][col]; }
  int line(size_t row) const { return lines_[row]; }
  // Numeric cell by column name, with the file:line: column: error.
  bool Number(size_t row, const std::string& name, double* v, std::string* error) const;
  bool Integer(size_t row, const std::string& name, int64_t* v, std::string* error) const;
  std::string Where(size_t row, const std::string& column) const;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::map<std::string, int> columns_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<int> lines_;
};

using Json = nlohmann::json;
// Parses a whole JSON file; errors name the byte offset.
bool ParseJsonFile(const std::string& path, Json* out, std::string* error);
// Parses one JSON text (e.g. a .jsonl line) labelled `where` in errors.
bool ParseJsonText(const std::string& text, const std::string& where, Json* out,
                   std::string* error);
// Calls fn(record, where) for each non-blank line of a JSON-lines file, with
// where = "file:line"; stops at the first invalid line or when fn fails.
bool ForEachJsonLine(const std::string& path,
                     const std::function<bool(const Json&, const std::string& where)>& fn,
                     std::string* error);
// Integer child `key` of object `j`; fails naming where + ": " + key.
bool JsonInteger(const Json& j, const std::string& key, const std::string& where, int64_t* v,
                 std::string* error);
// `j` must be a number (where = "file: json.path").
bool JsonNumber(const Json& j, const std::string& where, double* v, std::string* error);
// `j` must be an array of exactly n numbers (n < 0: any length).
bool JsonNumbers(const Json& j, int n, const std::string& where, std::vector<double>* v,
                 std::string* error);
// Child `key` of object `j`; fails naming where + "." + key.
bool JsonChild(const Json& j, const std::string& key, const std::string& where, const Json** child,
               std::string* error);

// A little-endian float32/float64 C-order .npy array, read as doubles.
struct NpyArray {
  std::vector<int64_t> shape;
  std::vector<double> data;
};
bool ReadNpy(const std::string& path, NpyArray* out, std::string* error);

// Rigid transform a_T_b: p_a = R p_b + t.
struct Rigid {
  Mat3 R = Mat3::Identity();
  Vec3 t = Vec3::Zero();
  Vec3 operator*(const Vec3& p) const { return R * p + t; }
  Rigid operator*(const Rigid& o) const { return {R * o.R, R * o.t + t}; }
  Rigid Inverse() const { return {R.transpose(), -(R.transpose() * t)}; }
};

// Rotation of a quaternion read from a file; fails unless |q| is within 1e-2
// of 1 (files round their unit quaternions), naming `where`.
bool QuatFromFile(double w, double x, double y, double z, const std::string& where, Mat3* R,
                  std::string* error);

// Frame numbers and stems of file names: data/file_names.h.
using wc::TrailingInteger;
inline std::string Stem(const std::string& path) { return FileStem(path); }
std::string BaseName(const std::string& path);
std::string ParentName(const std::string& path, int levels = 1);
bool IsDirectory(const std::string& path);
bool IsRegularFile(const std::string& path);
// Files directly in `dir` whose names end with `suffix`, sorted.
std::vector<std::string> ListFiles(const std::string& dir, const std::string& suffix);
std::string JoinPath(const std::string& a, const std::string& b);
std::string FormatDouble(double v);  // shortest round-trip ("%.17g" trimmed)

}  // namespace wc::formats
