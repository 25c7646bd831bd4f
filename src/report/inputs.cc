// JSON readers for the eval and ablation documents, with one-line errors that
// name the file and the JSON path of the offending value.
#include "report/inputs.h"

#include "formats/io_util.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

namespace wc {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Walks a document; the first failure is kept in `error` with its path.
struct Reader {
  std::string file;
  std::string* error;
  bool ok = true;

  bool Fail(const std::string& where, const std::string& what) {
    if (ok) *error = file + ": " + where + ": " + what;
    ok = false;
    return false;
  }
  const json* Get(const json& o, const std::string& where, const char* key, bool required = true) {
    if (!o.is_object()) {
      Fail(where, "expected an object");
      return nullptr;
    }
    const auto it = o.find(key);
    if (it == o.end()) {
      if (required) Fail(where, std::string("missing key '") + key + "'");
      return nullptr;
    }
    return &*it;
  }
  double Num(const json& o, const std::string& where, const char* key, bool required = true) {
    const json* v = Get(o, where, key, required);
    if (!v || v->is_null()) return kNaN;
    if (!v->is_number()) {
      Fail(where + "." + key, "expected a number");
      return kNaN;
    }
    return v->get<double>();
  }
  int Int(const json& o, const std::string& where, const char* key, bool required = true) {
    const json* v = Get(o, where, key, required);
    if (!v) return 0;
    if (!v->is_number_integer()) {
      Fail(where + "." + key, "expected an integer");
      return 0;
    }
    return v->get<int>();
  }
  std::string Str(const json& o, const std::string& where, const char* key, bool required = true) {
    const json* v = Get(o, where, key, required);
    if (!v) return "";
    if (!v->is_string()) {
      Fail(where + "." + key, "expected a string");
      return "";
    }
    return v->get<std::string>();
  }
  // An array of numbers (null = NaN); false if the key is absent.
  bool Nums(const json& o, const std::string& where, const char* key, std::vector<double>* out,
            bool required = false) {
    out->clear();
    const json* v = Get(o, where, key, required);
    if (!v) return false;
    if (!v->is_array()) return Fail(where + "." + key, "expected an array");
    for (size_t i = 0; i < v->size(); ++i) {
      const json& x = (*v)[i];
      if (x.is_null()) {
        out->push_back(kNaN);
      } else if (x.is_number()) {
        out->push_back(x.get<double>());
      } else {
        return Fail(where + "." + key + "[" + std::to_string(i) + "]", "expected a number");
      }
    }
    return true;
  }
  void Groups(const json& o, const std::string& where, const char* key,
              std::map<std::string, GroupEval>* out) {
    const json* g = Get(o, where, key, false);
    if (!g) return;
    if (!g->is_object()) {
      Fail(where + "." + key, "expected an object");
      return;
    }
    for (const auto& [name, e] : g->items()) {
      const std::string w = where + "." + key + "." + name;
      GroupEval ge;
      ge.frames = Int(e, w, "frames");
      ge.videos = Int(e, w, "videos");
      ge.median_deg = Num(e, w, "median_deg");
      ge.constant_median_deg = Num(e, w, "constant_median_deg");
      (*out)[name] = ge;
    }
  }
};

bool ParseJson(const std::string& path, json* doc, std::string* error) {
  if (!formats::ParseJsonFile(path, doc, error)) return false;
  if (!doc->is_object()) {
    *error = path + ": expected a JSON object at the top level";
    return false;
  }
  return true;
}

}  // namespace

bool ReadEvalReportJson(const std::string& path, EvalReport* r, std::string* error) {
  *r = EvalReport();
  json j;
  if (!ParseJson(path, &j, error)) return false;
  Reader rd{path, error};
  const std::string top = "(top)";
  r->median_deg = rd.Num(j, top, "median_deg");
  r->video_median_deg = rd.Num(j, top, "video_median_deg");
  r->constant_median_deg = rd.Num(j, top, "constant_median_deg");
  r->constant_video_median_deg = rd.Num(j, top, "constant_video_median_deg", false);
  r->frames = rd.Int(j, top, "frames");
  r->videos = rd.Int(j, top, "videos", false);
  r->gt_frames = rd.Int(j, top, "gt_frames", false);
  r->coverage = rd.Num(j, top, "coverage", false);
  if (const json* b = rd.Get(j, top, "blended", false)) {
    r->blended_median_deg = rd.Num(*b, "blended", "median_deg", false);
    r->blended_video_median_deg = rd.Num(*b, "blended", "video_median_deg", false);
  }
  if (const json* a = rd.Get(j, top, "per_axis", false)) {
    r->yaw_median_deg = rd.Num(*a, "per_axis", "yaw_median_deg", false);
    r->pitch_median_deg = rd.Num(*a, "per_axis", "pitch_median_deg", false);
    r->roll_median_deg = rd.Num(*a, "per_axis", "roll_median_deg", false);
  }
  rd.Groups(j, top, "per_activity", &r->per_activity);
  rd.Groups(j, top, "per_subject", &r->per_subject);
  const json* vids = rd.Get(j, top, "per_video");
  if (vids && !vids->is_array()) rd.Fail("per_video", "expected an array");
  if (!rd.ok) return false;
  for (size_t i = 0; i < vids->size() && rd.ok; ++i) {
    const json& o = (*vids)[i];
    const std::string w = "per_video[" + std::to_string(i) + "]";
    VideoEval v;
    v.video = rd.Str(o, w, "video");
    v.subject = rd.Str(o, w, "subject", false);
    v.activity = rd.Str(o, w, "activity", false);
    v.frames = rd.Int(o, w, "frames");
    v.gt_frames = rd.Int(o, w, "gt_frames", false);
    v.median_deg = rd.Num(o, w, "median_deg");
    v.constant_median_deg = rd.Num(o, w, "constant_median_deg");
    v.blended_median_deg = rd.Num(o, w, "blended_median_deg", false);
    std::vector<double> q;
    if (rd.Nums(o, w, "gtworld_R_predworld_wxyz", &q, true)) {
      const QuatWxyz qq{q.size() == 4 ? q[0] : 0, q.size() == 4 ? q[1] : 0,
                        q.size() == 4 ? q[2] : 0, q.size() == 4 ? q[3] : 0};
      if (q.size() != 4 || !IsUnitQuat(qq))
        rd.Fail(w + ".gtworld_R_predworld_wxyz", "expected a unit quaternion [w, x, y, z]");
      else
        v.gtworld_R_predworld = QuatToMatrix(qq);
    }
    std::vector<double> frame;
    if (rd.Nums(o, w, "frame", &frame)) {
      for (double f : frame) v.frame_index.push_back(static_cast<int>(f));
      rd.Nums(o, w, "error_deg", &v.error_deg, true);
      rd.Nums(o, w, "constant_error_deg", &v.constant_error_deg);
      rd.Nums(o, w, "yaw_error_deg", &v.yaw_deg);
      rd.Nums(o, w, "pitch_error_deg", &v.pitch_deg);
      rd.Nums(o, w, "roll_error_deg", &v.roll_deg);
      for (const auto* arr :
           {&v.error_deg, &v.constant_error_deg, &v.yaw_deg, &v.pitch_deg, &v.roll_deg})
        if (!arr->empty() && arr->size() != frame.size())
          rd.Fail(w, "per-frame arrays differ in length from 'frame' (" +
                         std::to_string(frame.size()) + ")");
    }
    r->per_video.push_back(std::move(v));
  }
  return rd.ok;
}

bool ReadAblationJson(const std::string& path, AblationReport* r, std::string* error) {
  *r = AblationReport();
  json j;
  if (!ParseJson(path, &j, error)) return false;
  Reader rd{path, error};
  const json* rows = rd.Get(j, "(top)", "rows");
  if (rows && !rows->is_array()) rd.Fail("rows", "expected an array");
  if (!rd.ok) return false;
  for (size_t i = 0; i < rows->size() && rd.ok; ++i) {
    const json& o = (*rows)[i];
    const std::string w = "rows[" + std::to_string(i) + "]";
    AblationRow row;
    row.method = rd.Str(o, w, "method");
    row.protocol = rd.Str(o, w, "protocol");
    const std::string arch = rd.Str(o, w, "arch", false),
                      features = rd.Str(o, w, "features", false),
                      target = rd.Str(o, w, "target", false);
    if (!arch.empty() && !ParseArch(arch, &row.config.arch))
      rd.Fail(w + ".arch", "unknown '" + arch + "'");
    if (!features.empty() && !ParseFeatureKind(features, &row.config.features.kind))
      rd.Fail(w + ".features", "unknown '" + features + "'");
    if (!target.empty() && !ParseTargetMode(target, &row.config.target))
      rd.Fail(w + ".target", "unknown '" + target + "'");
    if (rd.Get(o, w, "window", false)) row.config.window = rd.Int(o, w, "window");
    rd.Nums(o, w, "seed_median_deg", &row.seed_median_deg);
    rd.Nums(o, w, "seed_video_median_deg", &row.seed_video_median_deg);
    row.mean_deg = rd.Num(o, w, "mean_deg");
    row.std_deg = rd.Num(o, w, "std_deg", false);
    row.video_mean_deg = rd.Num(o, w, "video_mean_deg", false);
    row.constant_deg = rd.Num(o, w, "constant_deg");
    row.frames = rd.Int(o, w, "frames", false);
    r->rows.push_back(row);
  }
  if (const json* folds = rd.Get(j, "(top)", "folds", false)) {
    if (!folds->is_array()) rd.Fail("folds", "expected an array");
    for (size_t i = 0; rd.ok && i < folds->size(); ++i) {
      const json& o = (*folds)[i];
      const std::string w = "folds[" + std::to_string(i) + "]";
      FoldRow f;
      f.fold = rd.Int(o, w, "fold");
      f.subjects = rd.Int(o, w, "subjects", false);
      f.frames = rd.Int(o, w, "frames", false);
      f.gru4d_deg = rd.Num(o, w, "gru4d_deg");
      f.gru126d_deg = rd.Num(o, w, "gru126d_deg");
      f.delta_deg = rd.Num(o, w, "delta_deg", false);
      r->folds.push_back(f);
    }
  }
  if (const json* notes = rd.Get(j, "(top)", "notes", false))
    if (notes->is_array())
      for (const json& n : *notes)
        if (n.is_string()) r->notes.push_back(n.get<std::string>());
  r->trainings = rd.Get(j, "(top)", "trainings", false) ? rd.Int(j, "(top)", "trainings") : 0;
  r->seconds = rd.Num(j, "(top)", "seconds", false);
  return rd.ok;
}

}  // namespace wc
