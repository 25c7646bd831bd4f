// Camera tables: one pinhole camera per video, read from a CSV (the CLI's
// --cameras), and the extract options each video gets from it.
//
// Conventions as in geometry.h: OpenCV camera axes, metres. Image points are
// pixels with the centre of the top-left pixel at (0,0).
#pragma once

#include <string>
#include <vector>

#include "wristcompass/camera.h"

namespace wc {

// A CSV with the header video,fx,fy,cx,cy,width,height (those columns in any
// order; other columns are ignored) and one row per video: its id (VideoIdOf:
// a file's name without its extension, e.g. clips/P01-20240202-110250-177.mp4
// is P01-20240202-110250-177; an image folder's own name) and its pinhole
// camera in pixels of its width x height frames, in this header's convention
// (the centre of the top-left pixel at (0, 0)), without lens distortion.
// Blank lines are skipped; a field may be quoted (RFC 4180, on one line).
struct ExtractOptions;
struct CameraTableRow {
  std::string video;
  Intrinsics intrinsics;      // fx, fy, cx, cy; Distortion::kNone
  int width = 0, height = 0;  // of the frames
  int line = 0;               // in the file, for messages; 0: not from a file
};
struct CameraTable {
  std::string path;  // the file, as messages name it
  std::vector<CameraTableRow> rows;
  // Every row: a video id that no earlier row has, finite fx, fy > 0,
  // width, height >= 1 and the principal point inside the image (cx in
  // [-0.5, width - 0.5], cy likewise). False with "<path>:<line>: <what>".
  bool IsValid(std::string* error) const;
  // The row of the video `input` names: VideoIdOf(input), so a path with
  // folders and an extension or the bare id. Null when there is none.
  const CameraTableRow* Find(const std::string& input) const;
  // Find(), false with "<path>: no row for video 'X'" when there is none.
  bool Lookup(const std::string& input, const CameraTableRow** row, std::string* error) const;
  // False with "<path>:<line>: video 'X' has WxH frames, the row says WxH"
  // when width x height (the decoded frames') is not the row's size.
  bool CheckFrameSize(const CameraTableRow& row, int width, int height, std::string* error) const;
};
// Reads a camera table and checks it (IsValid). False naming the file (it
// cannot be opened, has no rows) or "<path>:<line>: ..." (a missing column
// in the header; in a row a missing or extra field, a field that is not a
// number, a size that is not a whole number of pixels, IsValid's checks).
bool ReadCameraTable(const std::string& path, CameraTable* out, std::string* error);
// The size of the frames of `input` (a video or an image folder): its first
// decoded frame's, as FrameReader gives it.
bool ProbeFrameSize(const std::string& input, double image_fps, int* width, int* height,
                    std::string* error);
// The options of each of `inputs` under `table`: `base` with the input's
// row's fx, fy, cx, cy (base's distortion kept), out[i] for inputs[i]. Every
// input is looked up before anything else (Lookup's message names the first
// without a row, and how many more have none); then, with `check_sizes`,
// each input's first frame is decoded and its size checked (CheckFrameSize).
// On failure `out` is left as it was.
bool CameraTableOptions(const CameraTable& table, const std::vector<std::string>& inputs,
                        const ExtractOptions& base, bool check_sizes,
                        std::vector<ExtractOptions>* out, std::string* error);

}  // namespace wc
