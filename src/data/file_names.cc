#include "data/file_names.h"

#include <cctype>

namespace wc {

std::string FileStem(const std::string& path) {
  std::string p = path;
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  const size_t slash = p.find_last_of('/');
  std::string name = slash == std::string::npos ? p : p.substr(slash + 1);
  const size_t dot = name.find_last_of('.');
  if (dot != std::string::npos && dot > 0) name.resize(dot);
  return name;
}

bool TrailingInteger(const std::string& name, int64_t* v) {
  const std::string s = FileStem(name);
  size_t e = s.size();
  while (e > 0 && !std::isdigit(static_cast<unsigned char>(s[e - 1]))) --e;
  size_t b = e;
  while (b > 0 && std::isdigit(static_cast<unsigned char>(s[b - 1]))) --b;
  if (b == e || e - b > 18) return false;
  *v = std::stoll(s.substr(b, e - b));
  return true;
}

}  // namespace wc
