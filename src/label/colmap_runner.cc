// COLMAP as a subprocess: spawn with the log redirected, the sequential
// pipeline's options, the text export and its reader.
#include "label/colmap_runner.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "data/child_process.h"
#include "label/sift_matches.h"
#include "wristcompass/formats.h"

namespace wc::label {
namespace fs = std::filesystem;

namespace {

std::string LastLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

std::string Join(const std::vector<double>& v) {
  std::ostringstream s;
  s.precision(12);
  for (size_t i = 0; i < v.size(); ++i) s << (i ? "," : "") << v[i];
  return s.str();
}

// Mean reprojection error over all observations: points3D.txt gives each
// point's mean error and its track (image, point2D pairs).
bool ReadPoints(const std::string& path, ColmapModel* model, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  std::string line;
  double sum = 0;
  int64_t observations = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream f(line);
    std::vector<double> v;
    double x;
    while (f >> x) v.push_back(x);
    if (v.size() < 8) continue;
    const int64_t track = static_cast<int64_t>(v.size() - 8) / 2;
    sum += v[7] * track;
    observations += track;
    ++model->points;
  }
  model->mean_reprojection_px = observations ? sum / observations : 0;
  return true;
}

}  // namespace

bool RunLogged(const std::vector<std::string>& argv, const std::string& log_path,
               const std::string& what, std::string* error) {
  ChildResult child;
  if (!RunChild(argv, log_path, true, &child, error)) {
    if (argv[0] == "colmap") *error += " (install Debian's colmap: scripts/setup)";
    return false;
  }
  if (child.exit_code == 0) return true;
  std::ostringstream s;
  s << what << " failed ("
    << (child.exit_code < 128 ? "exit " + std::to_string(child.exit_code)
                              : "signal " + std::to_string(child.exit_code - 128))
    << "): " << LastLine(log_path) << " (log: " << log_path << ")";
  *error = s.str();
  return false;
}

ColmapCamera ToColmapCamera(const Intrinsics& k, bool known) {
  ColmapCamera c;
  const double cx = k.cx + 0.5, cy = k.cy + 0.5;
  if (!known) {  // the field-of-view guess, refined in bundle adjustment
    c.model = "SIMPLE_RADIAL";
    c.params = {k.fx, cx, cy, 0};
    return c;
  }
  c.fixed = true;
  const auto& d = k.coeffs;
  switch (k.distortion) {
    case Distortion::kNone:
      c.model = "PINHOLE";
      c.params = {k.fx, k.fy, cx, cy};
      break;
    case Distortion::kRadialTangential:
      if (d[4] == 0) {
        c.model = "OPENCV";
        c.params = {k.fx, k.fy, cx, cy, d[0], d[1], d[2], d[3]};
      } else {
        c.model = "FULL_OPENCV";
        c.params = {k.fx, k.fy, cx, cy, d[0], d[1], d[2], d[3], d[4], 0, 0, 0};
      }
      break;
    case Distortion::kFisheye:
      c.model = "OPENCV_FISHEYE";
      c.params = {k.fx, k.fy, cx, cy, d[0], d[1], d[2], d[3]};
      break;
  }
  return c;
}

// COLMAP's RANSAC and sampling seed. Two runs of the mapper on one database
// with one thread gave identical poses; the whole pipeline (extraction,
// matching, mapping) still differs between runs by a fraction of a degree.
const char* const kSeed = "1";

namespace {

// The camera flags of feature_extractor and feature_importer.
std::vector<std::string> CameraFlags(const ColmapJob& job) {
  std::vector<std::string> flags = {"--ImageReader.single_camera", "1",
                                    "--ImageReader.camera_model", job.camera.model};
  if (!job.camera.params.empty()) {
    flags.push_back("--ImageReader.camera_params");
    flags.push_back(Join(job.camera.params));
  }
  return flags;
}

// COLMAP's own SIFT and FLANN matching of the sequential pairs.
bool ExtractAndMatch(const ColmapJob& job, const std::function<void(const std::string&)>& stage,
                     std::string* error) {
  const std::string dir = job.workdir, db = dir + "/db.db", log = dir + "/colmap.log";
  const std::string threads = std::to_string(job.threads);
  std::vector<std::string> extract = {job.colmap,
                                      "feature_extractor",
                                      "--random_seed",
                                      kSeed,
                                      "--database_path",
                                      db,
                                      "--image_path",
                                      dir + "/images",
                                      "--SiftExtraction.use_gpu",
                                      "0",
                                      "--SiftExtraction.num_threads",
                                      threads,
                                      "--SiftExtraction.max_image_size",
                                      std::to_string(job.max_image_size)};
  for (const std::string& flag : CameraFlags(job)) extract.push_back(flag);
  if (job.masks) {
    extract.push_back("--ImageReader.mask_path");
    extract.push_back(dir + "/masks");
  }
  if (stage) stage("features");
  if (!RunLogged(extract, log, "colmap feature_extractor", error)) return false;
  if (stage) stage("matching");
  return RunLogged({job.colmap, "sequential_matcher", "--random_seed", kSeed, "--database_path", db,
                    "--SiftMatching.use_gpu", "0", "--SiftMatching.num_threads", threads,
                    "--SequentialMatching.overlap", std::to_string(job.overlap)},
                   log, "colmap sequential_matcher", error);
}

// OpenCV's SIFT and brute-force matches of the same pairs, imported; COLMAP
// verifies them (two-view geometry) as its matcher would.
bool ImportSiftMatches(const ColmapJob& job, const std::function<void(const std::string&)>& stage,
                       std::string* error) {
  const std::string dir = job.workdir, db = dir + "/db.db", log = dir + "/colmap.log";
  if (stage) stage("features");
  SiftMatchOptions sift;
  sift.overlap = job.overlap;
  if (!WriteSiftMatches(dir, job.masks, sift, nullptr, error)) return false;
  std::vector<std::string> import = {
      job.colmap,     "feature_importer", "--database_path", db,
      "--image_path", dir + "/images",    "--import_path",   dir + "/features"};
  for (const std::string& flag : CameraFlags(job)) import.push_back(flag);
  if (!RunLogged(import, log, "colmap feature_importer", error)) return false;
  if (stage) stage("matching");
  return RunLogged(
      {job.colmap, "matches_importer", "--random_seed", kSeed, "--database_path", db,
       "--match_list_path", dir + "/matches.txt", "--match_type", "raw", "--SiftMatching.use_gpu",
       "0", "--SiftMatching.num_threads", std::to_string(job.threads)},
      log, "colmap matches_importer", error);
}

}  // namespace

bool RunSequentialSfm(const ColmapJob& job, const std::function<void(const std::string&)>& stage,
                      std::string* error) {
  const std::string dir = job.workdir, db = dir + "/db.db", log = dir + "/colmap.log";
  const std::string threads = std::to_string(job.threads);
  std::error_code ec;
  fs::remove(db, ec);
  fs::remove_all(dir + "/sparse", ec);
  fs::create_directories(dir + "/sparse", ec);
  if (!(job.opencv_sift ? ImportSiftMatches(job, stage, error)
                        : ExtractAndMatch(job, stage, error)))
    return false;
  const std::string refine = job.camera.fixed ? "0" : "1";
  if (stage) stage("mapping");
  // A worn camera mostly turns: little parallax between keyframes. COLMAP's
  // defaults (16 degree initial triangulation angle, 30 inliers to register)
  // registered 32 of 50 keyframes of a real Aria clip; these 47 of 50. Bundle
  // adjustment stops at a relative cost change of 1e-6 (COLMAP: 0, i.e. all
  // iterations) and runs globally every 30% of growth (10%): 35 s instead of
  // 104 s on a 30-keyframe clip, all 30 registered either way, relative
  // rotations 0.45 deg apart (median).
  // COLMAP's mapper exits 1 when it builds no model at all; that is a video
  // with nothing to register, which the caller reports as such.
  const bool mapped = RunLogged({job.colmap,
                                 "mapper",
                                 "--random_seed",
                                 kSeed,
                                 "--database_path",
                                 db,
                                 "--image_path",
                                 dir + "/images",
                                 "--output_path",
                                 dir + "/sparse",
                                 "--Mapper.num_threads",
                                 threads,
                                 "--Mapper.ba_refine_focal_length",
                                 refine,
                                 "--Mapper.ba_refine_principal_point",
                                 "0",
                                 "--Mapper.ba_refine_extra_params",
                                 refine,
                                 "--Mapper.init_min_tri_angle",
                                 "4",
                                 "--Mapper.init_min_num_inliers",
                                 "50",
                                 "--Mapper.abs_pose_min_num_inliers",
                                 "15",
                                 "--Mapper.filter_min_tri_angle",
                                 "0.5",
                                 "--Mapper.tri_min_angle",
                                 "0.5",
                                 "--Mapper.ba_global_function_tolerance",
                                 "1e-6",
                                 "--Mapper.ba_local_function_tolerance",
                                 "1e-6",
                                 "--Mapper.ba_global_images_ratio",
                                 "1.3",
                                 "--Mapper.ba_global_points_ratio",
                                 "1.3"},
                                log, "colmap mapper", error);
  return mapped || LastLine(log).find("failed to create sparse model") != std::string::npos;
}

bool ReadColmapModels(const ColmapJob& job, std::vector<ColmapModel>* models, std::string* error) {
  models->clear();
  std::error_code ec;
  std::vector<fs::path> dirs;
  for (const auto& entry : fs::directory_iterator(job.workdir + "/sparse", ec))
    if (entry.is_directory() && fs::exists(entry.path() / "images.bin"))
      dirs.push_back(entry.path());
  std::sort(dirs.begin(), dirs.end());
  for (const fs::path& dir : dirs) {
    const std::string txt = (fs::path(job.workdir) / "text" / dir.filename()).string();
    fs::create_directories(txt, ec);
    if (!RunLogged({job.colmap, "model_converter", "--input_path", dir.string(), "--output_path",
                    txt, "--output_type", "TXT"},
                   job.workdir + "/colmap.log", "colmap model_converter", error))
      return false;
    Dataset images;
    FormatOptions read;
    read.video = "model";
    if (!ReadColmapImages(txt + "/images.txt", read, &images, error)) return false;
    ColmapModel model;
    for (const Frame& f : images.sequences[0].frames)
      model.cam_R_world[f.index] = f.world_R_cam->transpose();
    if (!ReadPoints(txt + "/points3D.txt", &model, error)) return false;
    models->push_back(std::move(model));
  }
  std::stable_sort(models->begin(), models->end(), [](const ColmapModel& a, const ColmapModel& b) {
    return a.cam_R_world.size() > b.cam_R_world.size();
  });
  return true;
}

}  // namespace wc::label
