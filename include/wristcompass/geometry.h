// Rotations for WristCompass: SO(3) conversions, geodesic distance, Procrustes
// alignment, yaw/pitch/roll, and Kalman-RTS smoothing of keypoint tracks.
//
// CONVENTIONS (stated once, for the whole project)
//  * Camera frame: OpenCV. x right, y down, z forward (optical axis).
//  * Units: metres and seconds; radians inside the library, degrees only where a
//    name says so (`..._deg`) and in printed reports.
//  * `a_R_b` is the rotation matrix that maps a vector expressed in frame b into
//    frame a:  v_a = a_R_b * v_b.  Hence a_R_c = a_R_b * b_R_c and
//    b_R_a = a_R_b.transpose().  Ground truth in files is `world_R_cam`.
//  * Quaternions are Hamilton (i*j = k), unit, and are written to and read from
//    files scalar first: (qw, qx, qy, qz).  In memory we use the explicit struct
//    `QuatWxyz`; never serialise Eigen::Quaternion::coeffs() (that is x,y,z,w).
//    q and -q are the same rotation; `MatrixToQuat` returns qw >= 0.
//  * 6D rotation (Zhou et al. 2019): the first two COLUMNS of R, stored as
//    [R00 R10 R20 | R01 R11 R21].  `RotationFrom6D` orthonormalises them by
//    Gram-Schmidt (c0 = a/|a|, c1 = b - (c0.b) c0 normalised, c2 = c0 x c1).
//  * Yaw/pitch/roll of a camera rotation are taken about the CAMERA's own axes,
//    intrinsic Y-X-Z:  R = Ry(yaw) * Rx(pitch) * Rz(roll), where
//      yaw   about +y (down):    positive turns the optical axis (+z) towards +x,
//                                i.e. the camera pans to its right;
//      pitch about +x (right):   positive turns +z towards -y, i.e. tilts up;
//      roll  about +z (forward): positive turns +x towards +y (clockwise as
//                                seen from behind the camera).
//    Ranges: yaw, roll in (-pi, pi], pitch in [-pi/2, pi/2].
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <vector>

namespace wc {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

constexpr double kPi = 3.14159265358979323846;
inline double RadToDeg(double r) { return r * (180.0 / kPi); }
inline double DegToRad(double d) { return d * (kPi / 180.0); }

// A Hamilton quaternion with the scalar first, as stored in files.
struct QuatWxyz {
  double w = 1, x = 0, y = 0, z = 0;
};

// Rotation matrix of a quaternion. The quaternion need not be unit: it is
// normalised first. Precondition: norm > 0 (see `IsUnitQuat` to validate).
Mat3 QuatToMatrix(const QuatWxyz& q);
// Unit quaternion of a rotation matrix, with w >= 0. R must be a rotation.
QuatWxyz MatrixToQuat(const Mat3& R);
// True when |q| is within `tol` of 1 and all components are finite.
bool IsUnitQuat(const QuatWxyz& q, double tol = 1e-3);

// Gram-Schmidt of the 6D representation (see conventions). Degenerate input
// (a zero or parallel column) yields a valid rotation, never NaN.
Mat3 RotationFrom6D(const double six[6]);
Mat3 RotationFrom6D(const float six[6]);
// The first two columns of R in the 6D layout above.
std::array<double, 6> RotationTo6D(const Mat3& R);

// Exponential and logarithm maps of SO(3) (axis-angle vectors, radians).
Mat3 ExpSO3(const Vec3& omega);
// Accurate for every angle, including near 0 and near pi.
Vec3 LogSO3(const Mat3& R);

// The rotation a fraction t in [0, 1] of the way from A to B along the
// shortest geodesic: A Exp(t Log(A^T B)). Slerp(A, B, 0) = A, (A, B, 1) = B.
Mat3 Slerp(const Mat3& A, const Mat3& B, double t);

// Nearest rotation to an arbitrary 3x3 matrix in Frobenius norm (SVD).
Mat3 ProjectToSO3(const Mat3& M);

// Geodesic distance (radians, in [0, pi]) between two rotations: the angle of
// A^T B. Accurate near 0 and near pi (computed from the quaternion of A^T B
// with atan2, not from acos of the trace).
double GeodesicDistance(const Mat3& A, const Mat3& B);
inline double GeodesicDistanceDeg(const Mat3& A, const Mat3& B) {
  return RadToDeg(GeodesicDistance(A, B));
}

// Chordal L2 mean of rotations, projected to SO(3). Empty input -> identity.
Mat3 ChordalMean(const std::vector<Mat3>& Rs);
// Geodesic L1 median (Weiszfeld on SO(3), started from the chordal mean):
// the rotation minimising sum_i GeodesicDistance(M, R_i).
Mat3 GeodesicMedian(const std::vector<Mat3>& Rs, int max_iterations = 50);

// Per-video Procrustes alignment. Finds the single rotation
//   gtworld_R_predworld  (applied on the left of every prediction)
// that minimises the mean geodesic error between
//   gtworld_R_predworld * pred_world_R_cam[i]   and   gt_world_R_cam[i].
// Solved as the chordal L2 problem by SVD, then refined by Weiszfeld L1
// iterations (because d(G P, T) = d(G, T P^T), G is the L1 median of T_i P_i^T).
// Sizes must match; empty input returns identity.
Mat3 ProcrustesAlign(const std::vector<Mat3>& pred_world_R_cam,
                     const std::vector<Mat3>& gt_world_R_cam);

// Intrinsic Y-X-Z decomposition about the camera's axes (see conventions).
struct YawPitchRoll {
  double yaw = 0, pitch = 0, roll = 0;  // radians
};
YawPitchRoll ToYawPitchRoll(const Mat3& R);
Mat3 FromYawPitchRoll(const YawPitchRoll& ypr);

// Constant-velocity Kalman filter with Rauch-Tung-Striebel smoothing of a 3D
// track sampled at increasing `times` (seconds). Missing samples (has[i] false)
// are predicted only, never invented as measurements; the smoothed estimate is
// still returned for them. Each axis is filtered independently.
struct KalmanParams {
  // Process noise: continuous white acceleration of spectral density
  // accel_sigma^2 (so over dt the velocity variance grows by accel_sigma^2 dt).
  double accel_sigma = 2.0;     // m/s^2 per sqrt(Hz)
  double measure_sigma = 0.01;  // measurement noise, m
};
std::vector<Vec3> SmoothTrackRts(const std::vector<double>& times,
                                 const std::vector<Vec3>& positions, const std::vector<bool>& has,
                                 const KalmanParams& params);
// The causal half of the above: the forward Kalman filter estimate at each
// sample using only samples up to it (for live use). Same inputs and rules;
// NaN before the first detection, where a causal filter knows nothing.
std::vector<Vec3> FilterTrackKalman(const std::vector<double>& times,
                                    const std::vector<Vec3>& positions,
                                    const std::vector<bool>& has, const KalmanParams& params);

}  // namespace wc
