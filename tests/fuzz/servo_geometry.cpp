// Fuzz target: the servo module's geometry — project, image_jacobian, camera_ray_null,
// camera_centre (servo/image_jacobian.hpp) and view_angles, view_rotation, view_direction
// (servo/view_angles.hpp).
//
// Calibrations K [R | t] with fuzzed intrinsics and poses, arbitrary or rank-deficient 3×4
// matrices, points in front of, on or behind the camera plane, arbitrary and degenerate 2×3
// Jacobians, rotations (exact, perturbed, with signed zeros) and any angles. Contract: a
// non-finite argument always throws InvalidArgument; a result is finite and satisfies its
// defining equation — A [p; 1] ∝ [u v 1], J_im equal to central differences of project(),
// J_im N_im = 0 with |N_im| = 1, A [C; 1] = 0, view_rotation(view_angles(R)) = R with the
// angles in their documented ranges, an orthonormal view_rotation with det 1, and
// view_direction = view_rotation(angles)ᵀ e_z of unit length.

#include "fuzz_support.hpp"

#include <sensorimotor/servo/image_jacobian.hpp>
#include <sensorimotor/servo/view_angles.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

namespace fz = sensorimotor::fuzz;
namespace sv = sensorimotor::servo;

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix3d rotation(fz::Input& in) {
  return (Eigen::AngleAxisd(in.uniform(-kPi, kPi), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(in.uniform(-kPi, kPi), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(in.uniform(-kPi, kPi), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

sv::Calibration calibration(fz::Input& in) {
  sv::Calibration A;
  switch (in.integer(0, 3)) {
    case 0: {  // K [R | t]
      Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
      K(0, 0) = in.number(50.0, 2000.0);
      K(1, 1) = in.number(50.0, 2000.0);
      K(0, 1) = in.chance(32) ? in.number(-5.0, 5.0) : 0.0;
      K(0, 2) = in.number(0.0, 640.0);
      K(1, 2) = in.number(0.0, 480.0);
      Eigen::Matrix<double, 3, 4> Rt;
      Rt.leftCols<3>() = rotation(in);
      Rt.col(3) = in.vector(3, -2.0, 2.0);
      A = K * Rt;
      break;
    }
    case 1: A = in.matrix(3, 4, -10.0, 10.0); break;
    case 2: {  // rank-deficient left block
      A = in.matrix(3, 4, -10.0, 10.0);
      A.col(in.integer(0, 2)) = A.col(in.integer(0, 2)) * in.number(-2.0, 2.0);
      break;
    }
    default: A = in.number(-1.0, 1.0) * in.matrix(3, 4, -1.0, 1.0).cwiseProduct(in.matrix(3, 4, -1.0, 1.0)); break;
  }
  return A;
}

Eigen::Vector3d point(fz::Input& in, const sv::Calibration& A) {
  Eigen::Vector3d p = in.vector(3, -3.0, 3.0);
  if (in.chance(48) && std::abs(A(2, 2)) > 1e-9) {  // on the camera plane: s = 0
    p.z() = -(A(2, 0) * p.x() + A(2, 1) * p.y() + A(2, 3)) / A(2, 2);
  }
  return p;
}

bool finite_all(const sv::Calibration& A) { return fz::all_finite(A); }

void fuzz_projection(fz::Input& in) {
  const sv::Calibration A = calibration(in);
  const Eigen::Vector3d p = point(in, A);
  const bool finite = finite_all(A) && fz::all_finite(p);
  Eigen::Vector2d uv;
  const bool ok = fz::attempt([&] { uv = sv::project(A, p); }, {"project"});
  if (!finite) fz::require(!ok, "project throws on a non-finite A or p");
  sv::ImageJacobian J;
  std::string message;
  const bool ok_j = fz::attempt([&] { J = sv::image_jacobian(A, p); }, {"image_jacobian"}, &message);
  fz::require(ok || !ok_j, "image_jacobian throws whenever project does");
  if (ok && !ok_j) {
    fz::require(message.find("finite image Jacobian") != std::string::npos,
                "image_jacobian throws beyond project only when a derivative exceeds double's range", message);
  }
  Eigen::Vector3d C = Eigen::Vector3d::Zero();  // used below only where camera_centre returned it
  std::string centre_message;
  const bool ok_c = fz::attempt([&] { C = sv::camera_centre(A); }, {"camera_centre"}, &centre_message);
  if (!finite_all(A)) fz::require(!ok_c, "camera_centre throws on a non-finite A");
  // (Documented: a finite A whose centre −M⁻¹ a exceeds double's range throws, though it projects.)
  if (ok) {
    fz::require(ok_c || centre_message.find("finite optical centre") != std::string::npos,
                "a calibration that projects has an optical centre (or one beyond double's range)", centre_message);
  }
  if (ok_c) {
    fz::require(fz::all_finite(C), "the optical centre is finite");
    const Eigen::Vector3d h = A.leftCols<3>() * C + A.col(3);
    const double scale = A.leftCols<3>().cwiseAbs().maxCoeff() * C.cwiseAbs().maxCoeff() + A.col(3).cwiseAbs().maxCoeff();
    // (Plus C's underflow: a component below DBL_MIN keeps only an absolute accuracy of DBL_MIN,
    // e.g. a = 1e-300 under |M| = 1e30 puts C at 1e-330, which rounds to 0.)
    const double underflow = 3.0 * std::numeric_limits<double>::min() * A.leftCols<3>().cwiseAbs().maxCoeff();
    fz::require(h.cwiseAbs().maxCoeff() <= 1e-6 * scale + underflow, "A [C; 1] = 0");
  }
  if (!ok) return;
  fz::require(fz::all_finite(uv), "a projected pixel is finite");
  const Eigen::Vector3d h = A.leftCols<3>() * p + A.col(3);
  fz::require(h.z() > 0.0, "a projected point has s > 0");
  fz::require(fz::near(uv.x() * h.z(), h.x(), 1e-9) && fz::near(uv.y() * h.z(), h.y(), 1e-9), "s [u v 1] = A [p; 1] (eq. 1)");
  if (!ok_j) return;  // (a derivative beyond double's range, checked above)
  fz::require(fz::all_finite(J), "J_im is finite");
  // J_im (p − C) = 0: a move along the ray does not move the pixel (where the products fit double).
  if (ok_c && fz::max_abs(p - C) < 1e150 && fz::max_abs(J) < 1e150) {
    const Eigen::Vector3d ray = p - C;
    const double scale = J.cwiseAbs().maxCoeff() * ray.cwiseAbs().maxCoeff();
    fz::require((J * ray).cwiseAbs().maxCoeff() <= 1e-6 * (1e-300 + scale), "J_im (p - C) = 0",
                "|J ray| " + fz::text((J * ray).cwiseAbs().maxCoeff()) + ", scale " + fz::text(scale) + ", |C| " + fz::text(C.norm()) +
                    ", |p| " + fz::text(p.norm()) + ", s " + fz::text(h.z()) + ", |M| " + fz::text(A.leftCols<3>().norm()) +
                    ", det " + fz::text(A.leftCols<3>().determinant()));
  }
  // Central differences, where s is well away from 0 and the numbers moderate.
  const double step = 1e-6 * (1.0 + p.norm());
  const double rel = h.z() / (A.row(2).head<3>().norm() * step + 1e-300);
  if (rel > 1e3 && A.cwiseAbs().maxCoeff() < 1e4 && p.cwiseAbs().maxCoeff() < 1e3) {
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[c] = step;
      const Eigen::Vector3d h1 = A.leftCols<3>() * (p + d) + A.col(3), h0 = A.leftCols<3>() * (p - d) + A.col(3);
      const Eigen::Vector2d fd = (h1.head<2>() / h1.z() - h0.head<2>() / h0.z()) / (2.0 * step);
      // (Plus the rounding of the two pixels, a few ulps of |u, v| over the 2 step; a pixel of
      // 3e9 at s = 3e-10 gave a difference quotient 0.08 off an exact J_im.)
      const double pixel = std::max(fz::max_abs(h1.head<2>() / h1.z()), fz::max_abs(h0.head<2>() / h0.z()));
      const double tol = 1e-4 * (1.0 + J.cwiseAbs().maxCoeff()) + 8.0 * std::numeric_limits<double>::epsilon() * pixel / step;
      fz::require(std::abs(fd.x() - J(0, c)) <= tol && std::abs(fd.y() - J(1, c)) <= tol,
                  "J_im = d(u, v)/d(x, y, z) (eq. 2, central differences)");
    }
  }
  // N_im from this J_im is along the ray, pointing away when det M > 0.
  Eigen::Vector3d N;
  if (fz::attempt([&] { N = sv::camera_ray_null(J); }, {"camera_ray_null"}) && ok_c) {
    const double det = A.leftCols<3>().determinant();
    const Eigen::Vector3d d = p - C;
    const Eigen::Vector3d ray = d.stableNormalized();
    // (Moderate geometry only: with |p - C| near 1e200 the rows of J_im differ by 1e-200.)
    // (And a moderate scale of M: at |M| below 1e-6 J_im's rows lose their direction to rounding.)
    const double m_norm = A.leftCols<3>().norm();
    // (And rows of J_im that are not nearly parallel: N_im's direction error grows as 1 / |j_u × j_v|.)
    const double axes = J.row(0).stableNormalized().cross(J.row(1).stableNormalized()).norm();
    if (std::abs(det) > 1e-3 * std::pow(m_norm, 3) && m_norm > 1e-6 && m_norm < 1e6 && axes > 1e-3 && fz::max_abs(d) < 1e12 &&
        d.norm() > 1e-9) {
      fz::require(std::abs(std::abs(N.dot(ray)) - 1.0) <= 1e-6, "N_im is parallel to p - C",
                  "N.ray = " + std::to_string(N.dot(ray)) + ", det " + std::to_string(det) + ", |p - C| " + std::to_string((p - C).norm()) +
                      ", |C| " + std::to_string(C.norm()) + ", |M| " + std::to_string(A.leftCols<3>().norm()));
      fz::require((N.dot(ray) > 0.0) == (det > 0.0), "N_im points away from the camera when det M > 0");
    }
  }
}

void fuzz_ray_null(fz::Input& in) {
  sv::ImageJacobian J;
  switch (in.integer(0, 2)) {
    case 0: J = in.matrix(2, 3, -1e3, 1e3); break;
    case 1: J.row(0) = in.matrix(1, 3, -1.0, 1.0); J.row(1) = J.row(0) * in.number(-2.0, 2.0); break;  // parallel
    default: J = in.number(-1.0, 1.0) * in.matrix(2, 3, -1.0, 1.0); break;
  }
  Eigen::Vector3d N;
  const bool ok = fz::attempt([&] { N = sv::camera_ray_null(J); }, {"camera_ray_null"});
  if (!fz::all_finite(J) || J.row(0).isZero(0.0) || J.row(1).isZero(0.0)) fz::require(!ok, "camera_ray_null throws on a non-finite J_im or a zero row");
  if (!ok) return;
  fz::require(fz::all_finite(N) && std::abs(N.norm() - 1.0) <= 1e-12, "N_im is a unit vector (eq. 3)");
  // N_im's rounding grows as the rows turn parallel: ~ eps / |j_u x j_v|.
  const Eigen::Vector3d j_u = J.row(0).transpose().stableNormalized(), j_v = J.row(1).transpose().stableNormalized();
  const double tol = 1e-9 + 1e-14 / j_u.cross(j_v).norm();
  for (int r = 0; r < 2; ++r) {
    const Eigen::Vector3d row = J.row(r).transpose().stableNormalized();
    fz::require(std::abs(row.dot(N)) <= tol, "J_im N_im = 0 (eq. 3)");
  }
}

void fuzz_view_angles(fz::Input& in) {
  Eigen::Matrix3d R;
  switch (in.integer(0, 4)) {
    case 0: R = rotation(in); break;
    case 1: R = rotation(in) + 1e-7 * in.matrix(3, 3, -1.0, 1.0); break;
    case 2: R = in.matrix(3, 3, -1.0, 1.0); break;
    case 3: {  // an axis permutation with signs, zeros of either sign
      R = Eigen::Matrix3d::Zero();
      const int perm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
      const int* pr = perm[in.integer(0, 5)];
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) R(r, c) = in.boolean() ? -0.0 : 0.0;
        R(r, pr[r]) = in.boolean() ? 1.0 : -1.0;
      }
      break;
    }
    default: {
      sv::ViewAngles a{in.number(-2.0, 2.0), in.number(-4.0, 4.0), in.number(-4.0, 4.0)};
      if (!fz::attempt([&] { R = sv::view_rotation(a); }, {"view_rotation"})) return;
      break;
    }
  }
  sv::ViewAngles a;
  const bool ok = fz::attempt([&] { a = sv::view_angles(R); }, {"view_angles"});
  const bool rotation_ok = fz::all_finite(R) && (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-6 &&
                           std::abs(R.determinant() - 1.0) <= 1e-6;
  fz::require(ok == rotation_ok, "view_angles throws exactly when R is not a rotation (to 1e-6)");
  if (!ok) return;
  fz::require(std::isfinite(a.azimuth) && std::isfinite(a.elevation) && std::isfinite(a.rotation), "view angles are finite");
  fz::require(a.azimuth >= -kPi / 2 && a.azimuth <= kPi / 2, "azimuth in [-pi/2, pi/2]");
  fz::require(a.elevation > -kPi && a.elevation <= kPi, "elevation in (-pi, pi]");
  fz::require(a.rotation > -kPi && a.rotation <= kPi, "rotation in (-pi, pi]");
  const Eigen::Matrix3d back = sv::view_rotation(a);
  fz::require((back - R).cwiseAbs().maxCoeff() <= 1e-5, "view_rotation(view_angles(R)) = R");
}

void fuzz_view_rotation(fz::Input& in) {
  const sv::ViewAngles a{in.number(-2.0, 2.0), in.number(-4.0, 4.0), in.number(-4.0, 4.0)};
  const bool finite = std::isfinite(a.azimuth) && std::isfinite(a.elevation) && std::isfinite(a.rotation);
  Eigen::Matrix3d R;
  Eigen::Vector3d d;
  const bool ok_r = fz::attempt([&] { R = sv::view_rotation(a); }, {"view_rotation"});
  const bool ok_d = fz::attempt([&] { d = sv::view_direction(a); }, {"view_direction"});
  fz::require(ok_r == finite && ok_d == finite, "view_rotation and view_direction throw exactly on a non-finite angle");
  if (!finite) return;
  fz::require(fz::all_finite(R) && (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-9 &&
                  std::abs(R.determinant() - 1.0) <= 1e-9,
              "view_rotation is a rotation");
  fz::require(fz::all_finite(d) && std::abs(d.norm() - 1.0) <= 1e-9, "view_direction is a unit vector");
  fz::require((R.transpose() * Eigen::Vector3d::UnitZ() - d).cwiseAbs().maxCoeff() <= 1e-9, "view_direction = R^T e_z");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  const int calls = in.integer(1, 4);
  for (int c = 0; c < calls && !in.empty(); ++c) {
    switch (in.integer(0, 3)) {
      case 0: fuzz_projection(in); break;
      case 1: fuzz_ray_null(in); break;
      case 2: fuzz_view_angles(in); break;
      default: fuzz_view_rotation(in); break;
    }
  }
  return 0;
}
