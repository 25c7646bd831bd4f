// A video's record (records/NNNNNN.json) and the key of its inputs: what the
// task, the status and the merge agree on. Internal to src/batch.
#pragma once

#include <map>
#include <string>

#include "wristcompass/batch.h"

namespace wc {

// A file's or an image folder's size and latest modification time: when both
// are unchanged, the recorded sha256 of the video is taken as it is (as make
// and git do); otherwise the video is hashed again.
struct InputStamp {
  int64_t size = -1, mtime_ns = -1;
};
bool StampInput(const std::string& path, InputStamp* stamp);

// The sha256 of every option file a command names, hashed once per process.
class FileHashes {
 public:
  // False with the reason when `path` is a file that cannot be read.
  bool Get(const std::string& path, std::string* hex, std::string* error);

 private:
  std::map<std::string, std::string> hex_;
};

// sha256 over the version, the argv (without the executable's path), the
// sha256 of each argument that names a file, and `video_sha256`.
bool InputsKey(const BatchVideo& video, const std::string& video_sha256, FileHashes* files,
               std::string* key, std::string* error);

// The video's sha256: the stamp-cached one from `old` when the stamp is
// unchanged, else computed (a folder: the names and bytes of its files).
bool VideoSha256(const BatchVideo& video, const BatchRecord& old, const InputStamp& stamp,
                 bool may_hash, std::string* hex, std::string* error);

// Absent or unreadable: state kMissing.
BatchRecord ReadRecord(const std::string& path);
bool WriteRecord(const std::string& path, const BatchVideo& video, const BatchRecord& record,
                 std::string* error);

}  // namespace wc
