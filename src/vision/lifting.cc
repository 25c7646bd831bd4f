// 3D lifting of a hand by PnP: landmarks undistorted, a linear solve for the
// translation of the model's metric hand, then cv::solvePnP refinement.
#include <opencv2/calib3d.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "wristcompass/vision.h"

namespace wc {
namespace {

double RmsReprojection(const std::array<Vec3, kJointsPerHand>& camera,
                       const std::array<Eigen::Vector2d, kJointsPerHand>& image,
                       const Intrinsics& k) {
  double sum = 0;
  for (int i = 0; i < kJointsPerHand; ++i) {
    const Vec3& p = camera[i];
    if (!(p.z() > 1e-6)) return -1;
    const Eigen::Vector2d proj(k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy);
    sum += (proj - image[i]).squaredNorm();
  }
  return std::sqrt(sum / kJointsPerHand);
}

}  // namespace

double LiftHand(const std::array<Vec3, kJointsPerHand>& world,
                const std::array<Eigen::Vector2d, kJointsPerHand>& distorted, const Intrinsics& k,
                std::array<Vec3, kJointsPerHand>* camera) {
  // Everything below is pinhole geometry on the undistorted landmarks.
  std::array<Eigen::Vector2d, kJointsPerHand> image;
  for (int i = 0; i < kJointsPerHand; ++i) image[i] = UndistortPixel(k, distorted[i]);
  // The model's world axes are the camera's up to a small rotation, so with
  // R = I each joint gives two equations linear in t:
  //   fx tx - (u - cx) tz = (u - cx) Qz - fx Qx,  and likewise in y.
  Eigen::Matrix<double, 2 * kJointsPerHand, 3> a;
  Eigen::Matrix<double, 2 * kJointsPerHand, 1> b;
  for (int i = 0; i < kJointsPerHand; ++i) {
    const double du = image[i].x() - k.cx, dv = image[i].y() - k.cy;
    const Vec3& q = world[i];
    a.row(2 * i) << k.fx, 0, -du;
    b(2 * i) = du * q.z() - k.fx * q.x();
    a.row(2 * i + 1) << 0, k.fy, -dv;
    b(2 * i + 1) = dv * q.z() - k.fy * q.y();
  }
  const Vec3 t0 = a.colPivHouseholderQr().solve(b);
  std::array<Vec3, kJointsPerHand> linear;
  for (int i = 0; i < kJointsPerHand; ++i) linear[i] = world[i] + t0;
  double best = RmsReprojection(linear, image, k);
  *camera = linear;

  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> points;
  for (int i = 0; i < kJointsPerHand; ++i) {
    object.emplace_back(world[i].x(), world[i].y(), world[i].z());
    points.emplace_back(image[i].x(), image[i].y());
  }
  const cv::Matx33d kmat(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  cv::Vec3d rvec(0, 0, 0), tvec(t0.x(), t0.y(), t0.z());
  const bool ok = t0.z() > 0 && cv::solvePnP(object, points, kmat, cv::noArray(), rvec, tvec, true,
                                             cv::SOLVEPNP_ITERATIVE);
  if (ok) {
    cv::Matx33d r;
    cv::Rodrigues(rvec, r);
    Mat3 cam_R_hand;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) cam_R_hand(i, j) = r(i, j);
    const Vec3 t(tvec[0], tvec[1], tvec[2]);
    std::array<Vec3, kJointsPerHand> refined;
    for (int i = 0; i < kJointsPerHand; ++i) refined[i] = cam_R_hand * world[i] + t;
    const double rms = RmsReprojection(refined, image, k);
    if (rms >= 0 && (best < 0 || rms <= best)) {
      best = rms;
      *camera = refined;
    }
  }
  return best;
}

}  // namespace wc
