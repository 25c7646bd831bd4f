// EPIC Fields camera poses (COLMAP world-to-camera, one JSON per video) joined
// with a keypoints CSV, the paper's video filters, and the EPIC-style writer.
#include <algorithm>
#include <cmath>
#include <map>
#include <cstdio>

#include "wristcompass/internal/atomic_file.h"
#include "formats/io_util.h"
#include "formats/keypoints.h"
#include "wristcompass/csv.h"
#include "wristcompass/formats.h"

namespace wc {
namespace formats {

bool LoadKeypoints(const std::string& csv_path, Dataset* keypoints, Dataset* result,
                   std::string* error) {
  *keypoints = Dataset();
  if (!csv_path.empty() && !ReadSequenceCsv(csv_path, keypoints, error)) return false;
  *result = Dataset();
  result->wrists_only = keypoints->wrists_only;
  result->extra_columns = keypoints->extra_columns;
  return true;
}

bool FindKeypoints(const Dataset& keypoints, const std::string& csv_path, const std::string& video,
                   bool single_pose_video, const Sequence** found, std::string* error) {
  const int i = keypoints.Find(video);
  if (i >= 0) {
    *found = &keypoints.sequences[i];
    return true;
  }
  if (single_pose_video && keypoints.sequences.size() == 1) {
    *found = &keypoints.sequences[0];
    return true;
  }
  *error = csv_path + ": no video '" + video + "' (the keypoints CSV has " +
           std::to_string(keypoints.sequences.size()) + " videos)";
  return false;
}

Sequence JoinPoses(const std::map<int64_t, Mat3>& cam_R_world, const Sequence* keypoints,
                   double fps, size_t* covered) {
  Sequence seq;
  *covered = 0;
  if (keypoints) {
    seq = *keypoints;
    for (Frame& f : seq.frames) {
      auto it = cam_R_world.find(f.index);
      if (it == cam_R_world.end()) {
        f.world_R_cam.reset();
      } else {
        f.world_R_cam = it->second.transpose();
        ++*covered;
      }
    }
    return seq;
  }
  for (const auto& [index, R] : cam_R_world) {
    Frame f;
    f.index = index;
    f.time = index / fps;
    f.world_R_cam = R.transpose();
    seq.frames.push_back(std::move(f));
  }
  *covered = seq.frames.size();
  return seq;
}

}  // namespace formats

namespace {

using formats::Json;

bool ReadPose(const Json& v, size_t n, const std::string& where, Mat3* cam_R_world,
              std::string* error) {
  std::vector<double> p;
  if (!v.is_array() || v.size() != n) {
    *error = where + ": expected [qw,qx,qy,qz,tx,ty,tz" + (n == 8 ? ",frame_name]" : "]");
    return false;
  }
  for (int k = 0; k < 7; ++k) {
    double x = 0;
    if (!formats::JsonNumber(v[k], where + "[" + std::to_string(k) + "]", &x, error)) return false;
    p.push_back(x);
  }
  return formats::QuatFromFile(p[0], p[1], p[2], p[3], where + "[0..3]", cam_R_world, error);
}

bool FrameOfName(const Json& name, const std::string& where, int64_t* index, std::string* error) {
  if (!name.is_string()) {
    *error = where + ": frame name must be a string";
    return false;
  }
  if (!formats::TrailingInteger(name.get<std::string>(), index)) {
    *error = where + ": frame name '" + name.get<std::string>() + "' has no frame number";
    return false;
  }
  return true;
}

bool LoadEpicPoses(const std::string& path, std::map<int64_t, Mat3>* poses, std::string* error) {
  Json doc;
  const Json* images = nullptr;
  if (!formats::ParseJsonFile(path, &doc, error) ||
      !formats::JsonChild(doc, "images", path, &images, error))
    return false;
  const std::string w = path + ": images";
  if (images->is_array()) {
    for (size_t i = 0; i < images->size(); ++i) {
      const std::string wi = w + "[" + std::to_string(i) + "]";
      Mat3 R;
      int64_t index = 0;
      if (!ReadPose((*images)[i], 8, wi, &R, error) ||
          !FrameOfName((*images)[i][7], wi + "[7]", &index, error))
        return false;
      if (!poses->emplace(index, R).second) {
        *error = wi + ": frame " + std::to_string(index) + " appears twice";
        return false;
      }
    }
  } else if (images->is_object()) {
    for (auto it = images->begin(); it != images->end(); ++it) {
      const std::string wi = w + "[\"" + it.key() + "\"]";
      Mat3 R;
      int64_t index = 0;
      if (!FrameOfName(Json(it.key()), wi, &index, error) ||
          !ReadPose(it.value(), 7, wi, &R, error))
        return false;
      if (!poses->emplace(index, R).second) {
        *error = wi + ": frame " + std::to_string(index) + " appears twice";
        return false;
      }
    }
  } else {
    *error = w + ": expected a list or an object";
    return false;
  }
  return true;
}

// Median geodesic distance (degrees) of the rotations to their geodesic
// median: the error of the best constant prediction.
double ConstantBaselineDeg(const Sequence& seq) {
  std::vector<Mat3> Rs;
  for (const Frame& f : seq.frames)
    if (f.world_R_cam) Rs.push_back(*f.world_R_cam);
  if (Rs.empty()) return 0;
  const Mat3 M = GeodesicMedian(Rs);
  std::vector<double> d;
  for (const Mat3& R : Rs) d.push_back(GeodesicDistanceDeg(M, R));
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  double med = d[d.size() / 2];
  if (d.size() % 2 == 0) {
    const double lo = *std::max_element(d.begin(), d.begin() + d.size() / 2);
    med = 0.5 * (med + lo);
  }
  return med;
}

}  // namespace

bool ReadEpicFields(const std::vector<std::string>& json_files, const std::string& keypoints_csv,
                    const FormatOptions& options, Dataset* out, ReadReport* report,
                    std::string* error) {
  if (json_files.empty()) {
    *error = "epic-fields: no JSON file given";
    return false;
  }
  Dataset keypoints, result;
  if (!formats::LoadKeypoints(keypoints_csv, &keypoints, &result, error)) return false;
  for (const std::string& path : json_files) {
    std::map<int64_t, Mat3> poses;
    if (!LoadEpicPoses(path, &poses, error)) return false;
    const std::string video =
        json_files.size() == 1 && !options.video.empty() ? options.video : formats::Stem(path);
    const Sequence* kp = nullptr;
    if (!keypoints_csv.empty() && !formats::FindKeypoints(keypoints, keypoints_csv, video,
                                                          json_files.size() == 1, &kp, error))
      return false;
    size_t covered = 0;
    Sequence seq = formats::JoinPoses(poses, kp, options.fps, &covered);
    seq.video = video;
    const double coverage =
        seq.frames.empty() ? 0.0 : static_cast<double>(covered) / seq.frames.size();
    const double baseline = ConstantBaselineDeg(seq);
    char note[256];
    std::snprintf(note, sizeof note,
                  "%s: %zu frames, pose coverage %.1f%%, constant baseline %.2f deg", video.c_str(),
                  seq.frames.size(), 100 * coverage, baseline);
    std::string verdict;
    if (coverage < options.min_pose_coverage)
      verdict = " -> dropped (coverage below " +
                formats::FormatDouble(100 * options.min_pose_coverage) + "%)";
    else if (baseline < options.min_constant_baseline_deg)
      verdict = " -> dropped (baseline below " +
                formats::FormatDouble(options.min_constant_baseline_deg) + " deg)";
    if (report) report->notes.push_back(note + verdict);
    if (verdict.empty()) result.sequences.push_back(std::move(seq));
  }
  if (result.sequences.empty()) {
    *error = "epic-fields: every video was dropped by the filters (coverage >= " +
             formats::FormatDouble(options.min_pose_coverage) +
             ", baseline >= " + formats::FormatDouble(options.min_constant_baseline_deg) + " deg)";
    return false;
  }
  *out = std::move(result);
  return true;
}

bool WriteEpicFieldsJson(const std::string& path, const Sequence& sequence, std::string* error) {
  std::string s = "{\n  \"images\": {";
  bool first = true;
  for (const Frame& f : sequence.frames) {
    if (!f.world_R_cam) continue;
    const QuatWxyz q = MatrixToQuat(f.world_R_cam->transpose());  // cam_R_world
    char name[64];
    std::snprintf(name, sizeof name, "frame_%010lld.jpg", static_cast<long long>(f.index));
    s += first ? "\n" : ",\n";
    first = false;
    s += std::string("    \"") + name + "\": [" + formats::FormatDouble(q.w) + ", " +
         formats::FormatDouble(q.x) + ", " + formats::FormatDouble(q.y) + ", " +
         formats::FormatDouble(q.z) + ", 0, 0, 0]";
  }
  s += "\n  },\n  \"points\": []\n}\n";
  return WriteFileAtomic(path, s, error);
}

}  // namespace wc
