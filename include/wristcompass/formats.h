// Readers and writers for the formats researchers already have: HOT3D, Aria
// MPS, EPIC Fields, TACO, WiLoR/HaMeR/HaWoR keypoints in; TUM, COLMAP,
// EPIC-Fields-style JSON and the WristCompass CSV out; and a registry by name.
//
// COORDINATE CONVENTIONS OF EVERY FORMAT (stated once; the project's own are in
// geometry.h: OpenCV camera axes, metres, a_R_b maps b-frame vectors into a,
// world_R_cam is camera-to-world). "T_a_b" below is the rigid transform with
// rotation a_R_b and translation = origin of b expressed in a: p_a = T_a_b p_b.
//
//  HOT3D (one sequence folder, Aria or Quest 3; `metadata.json` "headset")
//   * headset_trajectory.csv  columns object_uid,timestamp[ns],t_wo_x..z[m],
//     q_wo_w,q_wo_x,q_wo_y,q_wo_z: T_world_device, quaternion SCALAR FIRST.
//   * umetrack_hand_pose_trajectory.jsonl / mano_hand_pose_trajectory.jsonl:
//     one JSON object a line, hand_poses."0" = LEFT, "1" = RIGHT;
//     wrist_xform {t_xyz, q_wxyz} is T_world_handmodel, scalar first, metres.
//     UmeTrack: the model's wrist landmark sits at the wrist_xform origin; the
//     21 landmarks come from forward kinematics with
//     umetrack_hand_user_profile.json (millimetres on disk; the model is a
//     left hand, the right hand mirrors the x column of wrist_xform), mapped
//     to the MediaPipe order (see kUmeTrackToMediaPipe in src/formats). MANO:
//     t_xyz is the MANO `transl`, NOT the wrist: the wrist is t_xyz + J0(betas),
//     which needs the licensed MANO model, so MANO is refused unless
//     FormatOptions::mano_j0_left/right are given (then wrists only).
//   * Aria camera: mps/slam/online_calibration.jsonl, CameraCalibrations[] with
//     Label "camera-rgb": T_Device_Camera {Translation, UnitQuaternion
//     [w,[x,y,z]]} (scalar first), camera -> device. Quest 3: camera_models.json
//     [{label, stream_id, T_Device_Camera {translation_xyz, quaternion_wxyz}}].
//   * Every HOT3D / Aria camera is mounted a quarter turn: its native frame is
//     that of the sideways sensor image. With FormatOptions::upright (default)
//     we use the frame of the upright image (the raw image turned 90 degrees
//     clockwise, as projectaria_tools' rotateCameraCalibCW90Deg and HOT3D's
//     own viewers do): native_R_upright = RotZ(-90 deg) = [[0,1,0],[-1,0,0],
//     [0,0,1]]. Then the left hand has x < 0 and the hands y > 0 (below).
//   * Output: joints p_cam = cam_R_world (p_world - t_world_cam),
//     world_R_cam = world_R_device * device_R_cam; time 0 at the first frame,
//     frame = round(time * fps). Frames are the timestamps of one image stream
//     (masks/mask_hand_pose_available.csv, stream_id; Aria "214-1" = RGB,
//     Quest 3 "1201-1") where the hand-pose and headset-pose masks are True.
//
//  Aria MPS (three files, any order)
//   * closed_loop_trajectory.csv: T_world_device with columns
//     tx_world_device..tz, qx_world_device, qy, qz, qw_world_device: the
//     quaternion is SCALAR LAST on disk. tracking_timestamp_us.
//   * wrist_and_palm_poses.csv (v1: wrist and palm; v2: + normals) and v3 /
//     hand_tracking_results (tx_left_landmark_{0..20}_device ...): positions
//     in the DEVICE frame, metres, landmarks in the UmeTrack order (5 =
//     wrist); a hand is absent when its *_tracking_confidence is <= 0.
//     v1/v2 give wrists only (Dataset::wrists_only).
//   * online_calibration.jsonl as for HOT3D Aria (nearest line in
//     tracking_timestamp_us). Each hand row is joined to the trajectory
//     sample nearest in time (within FormatOptions::max_join_gap_s, else the
//     frame has no world_R_cam).
//
//  EPIC Fields (one JSON per video, video id = file stem, e.g. P01_01.json)
//   * "images": a list of [qw,qx,qy,qz,tx,ty,tz,frame_name] or an object
//     {frame_name: [qw,qx,qy,qz,tx,ty,tz]}: WORLD-TO-CAMERA (COLMAP), scalar
//     first, OpenCV camera axes: cam_R_world = R(q), world_R_cam = R(q)^T.
//     The frame index is the integer in frame_name (frame_0000000123.jpg ->
//     123), matched against the keypoints CSV `frame` column.
//   * Video filters (the paper's): pose coverage = keypoint frames with a pose
//     / keypoint frames >= min_pose_coverage (0.7); constant baseline = median
//     geodesic distance of the video's poses to their geodesic median >=
//     min_constant_baseline_deg (10). Failing videos are dropped.
//
//  TACO (its published layout, leolyliu/TACO-Instructions)
//   * Egocentric_Camera_Parameters/<triplet>/<sequence>/
//     egocentric_frame_extrinsic.npy: float32/float64 array (N,4,4),
//     WORLD-TO-CAMERA (cam_T_world) per video frame 0..N-1, OpenCV axes.
//     Video id = <sequence>, activity = <triplet>, time = frame / fps.
//   * Hands: TACO publishes MANO parameters in torch pickles (needs torch and
//     the licensed MANO model), so the hands come from a keypoints CSV (e.g.
//     WiLoR run on Egocentric_RGB_Videos, converted with `--from wilor`).
//
//  WiLoR / HaMeR demos (one JSON per image, frame = last integer of the name)
//   * The demo's per-image lists: "all_joints" (n,21,3; MANO joints in the
//     OpenPose = MediaPipe order, relative to the hand model, x already
//     mirrored for left hands as demo.py does) or the raw "pred_keypoints_3d"
//     (mirroring then applied here), "all_cam_t" / "pred_cam_t_full" (n,3),
//     "all_right" / "is_right" (n, 1 = right). Camera frame (OpenCV):
//     p_cam = joint + cam_t. Of several detections of one hand, the first.
//  HaWoR (cam_space/<0 left|1 right>/<first>_<last>.json, as hawor_video.py)
//   * "init_trans" (1,T,3): MANO transl in the camera frame (OpenCV axes);
//     wrist = init_trans + J0(betas): needs FormatOptions::mano_j0_left/right.
//     Wrists only.
//
//  Outputs (rotation only: translation is written as zero, documented)
//   * TUM: "timestamp tx ty tz qx qy qz qw", the camera pose in the world
//     (world_R_cam), quaternion SCALAR LAST, tx..tz = 0. One video per file.
//   * COLMAP images.txt: "IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME" then a
//     (here empty) POINTS2D line; WORLD-TO-CAMERA (cam_R_world), scalar
//     first, TX..TZ = 0; NAME = <video>/frame_<10-digit frame>.jpg; CAMERA_ID 1.
//   * EPIC-Fields-style JSON: {"images": {frame_name: [qw..tz]}, "points": []}
//     world-to-camera as EPIC Fields (no "camera": intrinsics are unknown).
//   * WristCompass CSV: shared/spec/wristcompass-csv.md.
//
// Errors: one line naming the file, then the line (or JSON path) and the
// field, e.g. "a.csv:14: column q_wo_w: 'x' is not a number".
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "wristcompass/sequence.h"

namespace wc {

struct FormatOptions {
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  double fps = 30.0;                     // frame index <-> time where a format lacks one
  std::string video;                     // readers: video id override; writers: which video
  bool upright = true;                   // HOT3D / Aria: upright camera frame (see above)
  std::string camera;                    // HOT3D / Aria label; "" = camera-rgb / slam-left
  std::string stream;                    // HOT3D stream id; "" = 214-1 (Aria) / 1201-1
  std::string hot3d_hands = "umetrack";  // or "mano" (needs mano_j0_*)
  // MANO root joint J0(betas) of the rest template, metres, NaN = unknown; it
  // is added unrotated (smplx turns the hand about J0): wrist = transl + J0.
  std::array<double, 3> mano_j0_left{{kUnset, kUnset, kUnset}};
  std::array<double, 3> mano_j0_right{{kUnset, kUnset, kUnset}};
  double max_join_gap_s = 0.005;          // Aria MPS hands <-> trajectory
  double min_pose_coverage = 0.7;         // EPIC Fields video filter
  double min_constant_baseline_deg = 10;  // EPIC Fields video filter
};

// One line per video dropped or kept by a filter, for the CLI to print.
struct ReadReport {
  std::vector<std::string> notes;
};

// ---- Readers (each fills `out`, replacing its contents) ---------------------
bool ReadHot3d(const std::string& sequence_dir, const FormatOptions& options, Dataset* out,
               std::string* error);
// Files in any order: trajectory CSV, hands CSV, online_calibration.jsonl.
bool ReadAriaMps(const std::vector<std::string>& files, const FormatOptions& options, Dataset* out,
                 std::string* error);
// `keypoints_csv` may be empty: then the frames carry only ground truth.
bool ReadEpicFields(const std::vector<std::string>& json_files, const std::string& keypoints_csv,
                    const FormatOptions& options, Dataset* out, ReadReport* report,
                    std::string* error);
// `extrinsics` are egocentric_frame_extrinsic.npy files (or their folders).
bool ReadTaco(const std::vector<std::string>& extrinsics, const std::string& keypoints_csv,
              const FormatOptions& options, Dataset* out, std::string* error);
// Per-image JSON files, or folders of them (sorted by frame).
bool ReadWilorHamer(const std::vector<std::string>& inputs, const FormatOptions& options,
                    Dataset* out, std::string* error);
// The cam_space folder, or its <first>_<last>.json files under 0/ and 1/.
bool ReadHawor(const std::vector<std::string>& inputs, const FormatOptions& options, Dataset* out,
               std::string* error);
// Readers of the outputs, for round trips and for importing trajectories.
bool ReadTum(const std::string& path, const FormatOptions& options, Dataset* out,
             std::string* error);
bool ReadColmapImages(const std::string& path, const FormatOptions& options, Dataset* out,
                      std::string* error);
// Camera centres per frame: a CSV with the columns video, frame, x, y, z
// (metres; others ignored), as HD-EPIC's positions.csv. Errors read
// "<path>:<line>: column '<name>': <what>"; on failure `out` is untouched.
bool ReadCentresCsv(const std::string& path, CentreTable* out, std::string* error);

// ---- Writers (atomic; frames without world_R_cam are skipped) -------------
bool WriteTum(const std::string& path, const Sequence& sequence, std::string* error);

// Rotations written as they come, for streams (`run`): memory does not grow
// with the rows. "csv": video,frame,time,qw,qx,qy,qz (world_R_cam, scalar
// first; empty where a frame has none); "tum": as WriteTum (frames without a
// rotation left out). Atomic as every writer: nothing at `path` until Commit.
class RotationWriter {
 public:
  // Null (with the reason) for a format other than csv or tum.
  static std::unique_ptr<RotationWriter> Create(const std::string& path, const std::string& format,
                                                const std::string& video, std::string* error);
  ~RotationWriter();
  void Write(int64_t frame, double time, const std::optional<Mat3>& world_R_cam);
  bool Commit(std::string* error);

 private:
  RotationWriter();
  struct State;
  std::unique_ptr<State> state_;
};
bool WriteColmapImages(const std::string& path, const Dataset& data, std::string* error);
bool WriteEpicFieldsJson(const std::string& path, const Sequence& sequence, std::string* error);

// ---- Registry: `wristcompass convert --from NAME` / `--to NAME` -------------
struct FormatInfo {
  std::string name;    // e.g. "hot3d"
  std::string inputs;  // what the reader takes, for --help
  std::string summary;
  bool readable = false, writable = false;
};
const std::vector<FormatInfo>& Formats();
// `inputs` as the per-format reader above; for epic-fields and taco a
// WristCompass CSV among the inputs is the keypoints file.
bool ReadFormat(const std::string& name, const std::vector<std::string>& inputs,
                const FormatOptions& options, Dataset* out, ReadReport* report, std::string* error);
// Single-video formats (tum, epic-fields) need one video in `data` or
// FormatOptions::video naming one.
bool WriteFormat(const std::string& name, const std::string& path, const Dataset& data,
                 const FormatOptions& options, std::string* error);

}  // namespace wc
