// Dataset bookkeeping: frame counts, lookup by video id, and the invariant
// check shared by the CSV reader's guarantees and the writer's precondition.
#include <cmath>
#include <map>
#include <unordered_set>

#include "wristcompass/sequence.h"

namespace wc {

size_t Dataset::NumFrames() const {
  size_t n = 0;
  for (const Sequence& s : sequences) n += s.frames.size();
  return n;
}

int Dataset::Find(const std::string& video) const {
  for (size_t i = 0; i < sequences.size(); ++i)
    if (sequences[i].video == video) return static_cast<int>(i);
  return -1;
}

bool Dataset::IsValid(std::string* error) const {
  if (sequences.empty()) {
    *error = "no frames (the dataset has no videos)";
    return false;
  }
  const int joints = wrists_only ? 1 : kJointsPerHand;
  std::unordered_set<std::string> videos;
  for (const Sequence& seq : sequences) {
    const std::string v = "video '" + seq.video + "'";
    if (seq.video.empty()) {
      *error = "a video has an empty id";
      return false;
    }
    if (!videos.insert(seq.video).second) {
      *error = v + " appears twice";
      return false;
    }
    if (seq.frames.empty()) {
      *error = v + " has no frames";
      return false;
    }
    for (size_t i = 0; i < seq.frames.size(); ++i) {
      const Frame& f = seq.frames[i];
      const std::string where = v + " frame " + std::to_string(f.index) + ": ";
      if (i > 0 && f.index <= seq.frames[i - 1].index) {
        *error = where + "frame indices do not increase strictly (previous " +
                 std::to_string(seq.frames[i - 1].index) + ")";
        return false;
      }
      if (!std::isfinite(f.time)) {
        *error = where + "time is not finite";
        return false;
      }
      for (int h = 0; h < 2; ++h) {
        const Hand& hand = h == 0 ? f.right : f.left;
        if (!hand.present) continue;
        for (int j = 0; j < joints; ++j) {
          if (!hand.joints[j].allFinite()) {
            *error = where + (h == 0 ? "right" : "left") + " hand joint " + std::to_string(j) +
                     " is not finite";
            return false;
          }
        }
      }
      if (f.world_R_cam) {
        const Mat3& R = *f.world_R_cam;
        if (!R.allFinite() || (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
            R.determinant() <= 0) {
          *error = where + "world_R_cam is not a rotation";
          return false;
        }
      }
      if (f.extras.size() != extra_columns.size()) {
        *error = where + std::to_string(f.extras.size()) + " extra values for " +
                 std::to_string(extra_columns.size()) + " extra columns";
        return false;
      }
    }
  }
  return true;
}

bool AppendDataset(const Dataset& more, Dataset* data, std::string* error) {
  for (const Sequence& s : more.sequences)
    if (data->Find(s.video) >= 0) {
      *error = "video '" + s.video + "' is in both datasets";
      return false;
    }
  const bool same_extras = data->sequences.empty() || data->extra_columns == more.extra_columns;
  const bool was_empty = data->sequences.empty();
  data->sequences.insert(data->sequences.end(), more.sequences.begin(), more.sequences.end());
  data->wrists_only = (data->wrists_only && !was_empty) || more.wrists_only;
  if (was_empty) data->extra_columns = more.extra_columns;
  if (!same_extras) {
    data->extra_columns.clear();
    for (Sequence& s : data->sequences)
      for (Frame& f : s.frames) f.extras.clear();
  }
  return true;
}

Dataset Subset(const Dataset& data, const std::vector<int>& sequences) {
  Dataset out;
  out.wrists_only = data.wrists_only;
  out.extra_columns = data.extra_columns;
  out.sequences.reserve(sequences.size());
  for (int i : sequences)
    if (i >= 0 && i < static_cast<int>(data.sequences.size()))
      out.sequences.push_back(data.sequences[i]);
  return out;
}

int64_t JoinGroundTruth(const Dataset& truth, Dataset* tracks, int* unmatched_videos) {
  int64_t labelled = 0;
  *unmatched_videos = 0;
  for (Sequence& s : tracks->sequences)
    for (Frame& f : s.frames) f.world_R_cam.reset();
  for (const Sequence& t : truth.sequences) {
    const int s = tracks->Find(t.video);
    if (s < 0) {
      ++*unmatched_videos;
      continue;
    }
    Sequence& track = tracks->sequences[s];
    if (track.subject.empty()) track.subject = t.subject;
    if (track.activity.empty()) track.activity = t.activity;
    std::map<int64_t, const Mat3*> by_index;
    for (const Frame& f : t.frames)
      if (f.world_R_cam) by_index[f.index] = &*f.world_R_cam;
    for (Frame& f : track.frames) {
      const auto it = by_index.find(f.index);
      if (it == by_index.end()) continue;
      f.world_R_cam = *it->second;
      ++labelled;
    }
  }
  return labelled;
}

}  // namespace wc
