// Per-frame hand keypoints saved from the WiLoR / HaMeR demos and HaWoR's
// camera-space results, mapped to the right/left columns (see formats.h).
#include <cmath>
#include <map>

#include "formats/io_util.h"
#include "wristcompass/formats.h"

namespace wc {
namespace {

using formats::Json;

// The first key of `names` present in `doc`, or nullptr.
const Json* AnyOf(const Json& doc, std::initializer_list<const char*> names, std::string* found) {
  for (const char* n : names)
    if (doc.is_object() && doc.contains(n)) {
      *found = n;
      return &doc[n];
    }
  return nullptr;
}

std::vector<std::string> Expand(const std::vector<std::string>& inputs) {
  std::vector<std::string> files;
  for (const auto& in : inputs) {
    if (formats::IsDirectory(in)) {
      for (const auto& f : formats::ListFiles(in, ".json")) files.push_back(f);
    } else {
      files.push_back(in);
    }
  }
  return files;
}

Frame EmptyFrame(int64_t index, double fps) {
  Frame f;
  f.index = index;
  f.time = index / fps;
  return f;
}

bool Finish(std::map<int64_t, Frame>* frames, const std::string& video, bool wrists_only,
            Dataset* out, std::string* error) {
  if (frames->empty()) {
    *error = "no frame found in the inputs";
    return false;
  }
  Sequence seq;
  seq.video = video;
  for (auto& [index, f] : *frames) seq.frames.push_back(std::move(f));
  *out = Dataset();
  out->wrists_only = wrists_only;
  out->sequences.push_back(std::move(seq));
  return true;
}

}  // namespace

bool ReadWilorHamer(const std::vector<std::string>& inputs, const FormatOptions& options,
                    Dataset* out, std::string* error) {
  const std::vector<std::string> files = Expand(inputs);
  std::map<int64_t, Frame> frames;
  for (const std::string& path : files) {
    int64_t index = 0;
    if (!formats::TrailingInteger(path, &index)) {
      *error = path + ": file name has no frame number";
      return false;
    }
    Json doc;
    if (!formats::ParseJsonFile(path, &doc, error)) return false;
    std::string kname, tname, rname;
    const Json* joints = AnyOf(doc, {"all_joints", "pred_keypoints_3d"}, &kname);
    const Json* cam_t = AnyOf(doc, {"all_cam_t", "pred_cam_t_full"}, &tname);
    const Json* right = AnyOf(doc, {"all_right", "is_right", "right"}, &rname);
    if (!joints || !cam_t || !right) {
      *error = path + ": missing field '" +
               std::string(!joints  ? "all_joints"
                           : !cam_t ? "all_cam_t"
                                    : "all_right") +
               "'";
      return false;
    }
    if (!joints->is_array() || !cam_t->is_array() || !right->is_array() ||
        cam_t->size() != joints->size() || right->size() != joints->size()) {
      *error = path + ": " + kname + ", " + tname + " and " + rname +
               " must be arrays of one entry per detection";
      return false;
    }
    // Raw network output is not yet mirrored for left hands; the demo's
    // all_joints is (joints[:, 0] *= 2 * is_right - 1).
    const bool mirror = kname == "pred_keypoints_3d";
    if (frames.count(index)) {
      *error = path + ": frame " + std::to_string(index) + " given twice";
      return false;
    }
    Frame f = EmptyFrame(index, options.fps);
    for (size_t d = 0; d < joints->size(); ++d) {
      const std::string wd = "[" + std::to_string(d) + "]";
      double is_right = 0;
      std::vector<double> t;
      if (!formats::JsonNumber((*right)[d], path + ": " + rname + wd, &is_right, error) ||
          !formats::JsonNumbers((*cam_t)[d], 3, path + ": " + tname + wd, &t, error))
        return false;
      if (is_right != 0 && is_right != 1) {
        *error = path + ": " + rname + wd + ": handedness must be 0 (left) or 1 (right)";
        return false;
      }
      const Json& jd = (*joints)[d];
      if (!jd.is_array() || jd.size() != kJointsPerHand) {
        *error = path + ": " + kname + wd + ": expected 21 joints";
        return false;
      }
      Hand& hand = is_right == 1 ? f.right : f.left;
      if (hand.present) continue;  // the first detection of each hand
      hand.present = true;
      for (int k = 0; k < kJointsPerHand; ++k) {
        std::vector<double> p;
        if (!formats::JsonNumbers(
                jd[k], 3, path + ": " + kname + wd + "[" + std::to_string(k) + "]", &p, error))
          return false;
        if (mirror && is_right == 0) p[0] = -p[0];
        hand.joints[k] = Vec3(p[0] + t[0], p[1] + t[1], p[2] + t[2]);
      }
    }
    frames.emplace(index, std::move(f));
  }
  const std::string video = !options.video.empty() ? options.video
                            : files.empty()        ? ""
                                                   : formats::ParentName(files.front(), 1);
  return Finish(&frames, video, false, out, error);
}

bool ReadHawor(const std::vector<std::string>& inputs, const FormatOptions& options, Dataset* out,
               std::string* error) {
  std::vector<std::string> files;
  std::string video = options.video;
  for (const auto& in : inputs) {
    if (formats::IsDirectory(in) && formats::IsDirectory(formats::JoinPath(in, "0"))) {
      for (const char* side : {"0", "1"})
        for (const auto& f : formats::ListFiles(formats::JoinPath(in, side), ".json"))
          files.push_back(f);
      if (video.empty()) video = formats::ParentName(formats::JoinPath(in, "0"), 2);
    } else {
      files.push_back(in);
    }
  }
  if (std::isnan(options.mano_j0_left[0]) || std::isnan(options.mano_j0_right[0])) {
    *error =
        "hawor: init_trans is the MANO translation, not the wrist; give the MANO "
        "root joints J0 (--mano-j0-left/--mano-j0-right, metres)";
    return false;
  }
  std::map<int64_t, Frame> frames;
  for (const std::string& path : files) {
    const std::string side = formats::ParentName(path, 1);
    if (side != "0" && side != "1") {
      *error = path + ": must sit in cam_space/0 (left) or cam_space/1 (right)";
      return false;
    }
    const bool right = side == "1";
    const std::string stem = formats::Stem(path);
    const size_t us = stem.find('_');
    int64_t first = 0, last = 0;
    if (us == std::string::npos || !formats::ParseInt64(stem.substr(0, us), &first) ||
        !formats::ParseInt64(stem.substr(us + 1), &last) || last < first) {
      *error = path + ": name must be <first frame>_<last frame>.json";
      return false;
    }
    Json doc;
    const Json* trans = nullptr;
    if (!formats::ParseJsonFile(path, &doc, error) ||
        !formats::JsonChild(doc, "init_trans", path, &trans, error))
      return false;
    const int64_t n = last - first + 1;
    if (!trans->is_array() || trans->size() != 1 || !(*trans)[0].is_array() ||
        static_cast<int64_t>((*trans)[0].size()) != n) {
      *error = path + ": init_trans: expected shape (1, " + std::to_string(n) + ", 3)";
      return false;
    }
    const auto& j0 = right ? options.mano_j0_right : options.mano_j0_left;
    for (int64_t i = 0; i < n; ++i) {
      std::vector<double> t;
      if (!formats::JsonNumbers((*trans)[0][i], 3,
                                path + ": init_trans[0][" + std::to_string(i) + "]", &t, error))
        return false;
      auto it = frames.find(first + i);
      if (it == frames.end())
        it = frames.emplace(first + i, EmptyFrame(first + i, options.fps)).first;
      Hand& hand = right ? it->second.right : it->second.left;
      hand.present = true;
      hand.joints[0] = Vec3(t[0] + j0[0], t[1] + j0[1], t[2] + j0[2]);
    }
  }
  return Finish(&frames, video, true, out, error);
}

}  // namespace wc
