// The registry of formats by name behind `wristcompass convert --from/--to`.
#include <cstring>

#include "formats/io_util.h"
#include "wristcompass/csv.h"
#include "wristcompass/formats.h"

namespace wc {
namespace {

bool EndsWith(const std::string& s, const char* suffix) {
  const size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

// Splits inputs into the keypoints CSV (at most one) and the rest.
bool SplitKeypoints(const std::string& format, const std::vector<std::string>& inputs,
                    std::vector<std::string>* rest, std::string* csv, std::string* error) {
  for (const auto& in : inputs) {
    if (EndsWith(in, ".csv")) {
      if (!csv->empty()) {
        *error = format + ": more than one keypoints CSV (" + *csv + ", " + in + ")";
        return false;
      }
      *csv = in;
    } else {
      rest->push_back(in);
    }
  }
  return true;
}

bool ExactlyOne(const std::string& format, const std::vector<std::string>& inputs,
                std::string* error) {
  if (inputs.size() == 1) return true;
  *error = format + ": expects one input, got " + std::to_string(inputs.size());
  return false;
}

const Sequence* PickVideo(const std::string& format, const Dataset& data,
                          const FormatOptions& options, std::string* error) {
  if (!options.video.empty()) {
    const int i = data.Find(options.video);
    if (i < 0) {
      *error = format + ": no video '" + options.video + "' in the data";
      return nullptr;
    }
    return &data.sequences[i];
  }
  if (data.sequences.size() != 1) {
    *error = format + " holds one video and the data has " + std::to_string(data.sequences.size()) +
             "; pick one with --video";
    return nullptr;
  }
  return &data.sequences[0];
}

}  // namespace

const std::vector<FormatInfo>& Formats() {
  static const std::vector<FormatInfo> formats = {
      {"wristcompass", "DATA.csv", "WristCompass sequence CSV", true, true},
      {"hot3d", "SEQUENCE_DIR", "HOT3D Aria / Quest 3 sequence (UmeTrack hands)", true, false},
      {"aria-mps", "closed_loop_trajectory.csv wrist_and_palm_poses.csv online_calibration.jsonl",
       "Aria MPS SLAM trajectory + hand tracking (v1, v2, v3)", true, false},
      {"epic-fields", "VIDEO.json... [KEYPOINTS.csv]",
       "EPIC Fields COLMAP poses (+ keypoints, video filters)", true, true},
      {"taco", "egocentric_frame_extrinsic.npy|SEQUENCE_DIR... [KEYPOINTS.csv]",
       "TACO egocentric camera extrinsics (+ keypoints)", true, false},
      {"wilor", "FRAME.json...|DIR", "WiLoR demo keypoints + camera translation", true, false},
      {"hamer", "FRAME.json...|DIR", "HaMeR demo keypoints + camera translation", true, false},
      {"hawor", "cam_space DIR", "HaWoR camera-space MANO translations (wrists)", true, false},
      {"tum", "TRAJ.txt", "TUM trajectory 'timestamp tx ty tz qx qy qz qw'", true, true},
      {"colmap", "images.txt", "COLMAP images.txt (world-to-camera)", true, true},
  };
  return formats;
}

bool ReadFormat(const std::string& name, const std::vector<std::string>& inputs,
                const FormatOptions& options, Dataset* out, ReadReport* report,
                std::string* error) {
  if (inputs.empty()) {
    *error = name + ": no input given";
    return false;
  }
  if (name == "wristcompass")
    return ExactlyOne(name, inputs, error) && ReadSequenceCsv(inputs[0], out, error);
  if (name == "hot3d")
    return ExactlyOne(name, inputs, error) && ReadHot3d(inputs[0], options, out, error);
  if (name == "aria-mps") return ReadAriaMps(inputs, options, out, error);
  if (name == "epic-fields" || name == "taco") {
    std::vector<std::string> rest;
    std::string csv;
    if (!SplitKeypoints(name, inputs, &rest, &csv, error)) return false;
    return name == "taco" ? ReadTaco(rest, csv, options, out, error)
                          : ReadEpicFields(rest, csv, options, out, report, error);
  }
  if (name == "wilor" || name == "hamer") return ReadWilorHamer(inputs, options, out, error);
  if (name == "hawor") return ReadHawor(inputs, options, out, error);
  if (name == "tum")
    return ExactlyOne(name, inputs, error) && ReadTum(inputs[0], options, out, error);
  if (name == "colmap")
    return ExactlyOne(name, inputs, error) && ReadColmapImages(inputs[0], options, out, error);
  *error = "unknown format '" + name + "' (see convert --list)";
  return false;
}

bool WriteFormat(const std::string& name, const std::string& path, const Dataset& data,
                 const FormatOptions& options, std::string* error) {
  if (name == "wristcompass") {
    if (options.video.empty()) return WriteSequenceCsv(path, data, error);
    const Sequence* seq = PickVideo(name, data, options, error);
    if (!seq) return false;
    Dataset one = data;
    one.sequences = {*seq};
    return WriteSequenceCsv(path, one, error);
  }
  if (name == "tum" || name == "epic-fields") {
    const Sequence* seq = PickVideo(name, data, options, error);
    if (!seq) return false;
    return name == "tum" ? WriteTum(path, *seq, error) : WriteEpicFieldsJson(path, *seq, error);
  }
  if (name == "colmap") {
    if (options.video.empty()) return WriteColmapImages(path, data, error);
    const Sequence* seq = PickVideo(name, data, options, error);
    if (!seq) return false;
    Dataset one;
    one.sequences = {*seq};
    return WriteColmapImages(path, one, error);
  }
  for (const auto& f : Formats())
    if (f.name == name) {
      *error = name + " is an input format only";
      return false;
    }
  *error = "unknown format '" + name + "' (see convert --list)";
  return false;
}

}  // namespace wc
