// Records of finished videos and the key of their inputs (see records.h).
#include "batch/records.h"

#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "wristcompass/internal/atomic_file.h"
#include "data/sha256.h"
#include "wristcompass/version.h"

namespace wc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

int64_t MtimeNs(const struct stat& st) {
  return static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
}

std::vector<std::string> SortedFiles(const std::string& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.is_regular_file(ec)) files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

bool HashFolder(const std::string& dir, std::string* hex, std::string* error) {
  Sha256 h;
  std::vector<char> buf(1 << 20);
  for (const std::string& f : SortedFiles(dir)) {
    const std::string name = fs::path(f).filename().string();
    h.Update(name.data(), name.size() + 1);  // with its terminating NUL
    std::ifstream in(f, std::ios::binary);
    if (!in) {
      *error = f + ": cannot be read";
      return false;
    }
    while (in.read(buf.data(), buf.size()) || in.gcount() > 0)
      h.Update(buf.data(), static_cast<size_t>(in.gcount()));
  }
  *hex = h.HexDigest();
  return true;
}

const char* kStates[] = {"missing", "done", "failed", "stale"};

}  // namespace

const char* BatchStateName(BatchState state) { return kStates[static_cast<int>(state)]; }

bool StampInput(const std::string& path, InputStamp* stamp) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) return false;
  if (!S_ISDIR(st.st_mode)) {
    *stamp = {static_cast<int64_t>(st.st_size), MtimeNs(st)};
    return true;
  }
  *stamp = {0, MtimeNs(st)};
  for (const std::string& f : SortedFiles(path)) {
    if (stat(f.c_str(), &st) != 0) return false;
    stamp->size += st.st_size;
    stamp->mtime_ns = std::max(stamp->mtime_ns, MtimeNs(st));
  }
  return true;
}

bool FileHashes::Get(const std::string& path, std::string* hex, std::string* error) {
  auto it = hex_.find(path);
  if (it != hex_.end()) {
    *hex = it->second;
    return true;
  }
  uint64_t size = 0;
  if (!Sha256File(path, hex, &size, error)) return false;
  hex_[path] = *hex;
  return true;
}

bool InputsKey(const BatchVideo& video, const std::string& video_sha256, FileHashes* files,
               std::string* key, std::string* error) {
  Sha256 h;
  const std::string version = std::string("wristcompass ") + Version();
  h.Update(version.data(), version.size() + 1);
  std::error_code ec;
  for (size_t i = 1; i < video.argv.size(); ++i) {
    const std::string& arg = video.argv[i];
    h.Update(arg.data(), arg.size() + 1);
    if (arg == video.path || arg == video.output || !fs::is_regular_file(arg, ec)) continue;
    std::string hex;
    if (!files->Get(arg, &hex, error)) return false;
    h.Update(hex.data(), hex.size() + 1);
  }
  h.Update(video_sha256.data(), video_sha256.size());
  *key = h.HexDigest();
  return true;
}

bool VideoSha256(const BatchVideo& video, const BatchRecord& old, const InputStamp& stamp,
                 bool may_hash, std::string* hex, std::string* error) {
  if (!old.video_sha256.empty() && old.video_size == stamp.size &&
      old.video_mtime_ns == stamp.mtime_ns) {
    *hex = old.video_sha256;
    return true;
  }
  if (!may_hash) {
    hex->clear();
    return true;
  }
  std::error_code ec;
  if (fs::is_directory(video.path, ec)) return HashFolder(video.path, hex, error);
  uint64_t size = 0;
  return Sha256File(video.path, hex, &size, error);
}

BatchRecord ReadRecord(const std::string& path) {
  BatchRecord r;
  std::ifstream in(path);
  if (!in) return r;
  try {
    const json j = json::parse(in);
    const std::string state = j.at("state").get<std::string>();
    r.state = state == "done" ? BatchState::kDone : BatchState::kFailed;
    r.key = j.value("key", "");
    r.error = j.value("error", "");
    r.job = j.value("job", "");
    r.host = j.value("host", "");
    r.finished = j.value("finished", "");
    r.video_sha256 = j.value("video_sha256", "");
    r.video_size = j.value("video_size", int64_t{-1});
    r.video_mtime_ns = j.value("video_mtime_ns", int64_t{-1});
    r.output_size = j.value("output_size", int64_t{-1});
    r.output_sha256 = j.value("output_sha256", "");
    r.seconds = j.value("seconds", 0.0);
    r.peak_rss_kb = j.value("peak_rss_kb", int64_t{0});
    r.exit_code = j.value("exit_code", 0);
  } catch (const std::exception&) {
    return BatchRecord();  // a torn or foreign file counts as no record
  }
  return r;
}

bool WriteRecord(const std::string& path, const BatchVideo& video, const BatchRecord& r,
                 std::string* error) {
  json j = {{"index", video.index},
            {"id", video.id},
            {"state", BatchStateName(r.state)},
            {"key", r.key},
            {"job", r.job},
            {"host", r.host},
            {"finished", r.finished},
            {"video_sha256", r.video_sha256},
            {"video_size", r.video_size},
            {"video_mtime_ns", r.video_mtime_ns},
            {"seconds", r.seconds},
            {"peak_rss_kb", r.peak_rss_kb},
            {"exit_code", r.exit_code}};
  if (r.state == BatchState::kDone) {
    j["output_size"] = r.output_size;
    j["output_sha256"] = r.output_sha256;
  } else {
    j["error"] = r.error;
  }
  return WriteFileAtomic(path, j.dump(2) + "\n", error);
}

}  // namespace wc
