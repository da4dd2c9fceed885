// 03_object_observation: Fig. 9 of 001 on the testbed arm — the range of directions of view
// reached by three controllers while rotating a grasped ball in depth.
//
// The ARMAR-III-like 7-DOF arm holds a ball before its fixed camera. Each method first brings
// the ball to the image centre at 110 px (eq. 7–8, 10 s), then rotates it about j_u at
// ±0.2 rad/s and about j_v at 0.02 rad/s (§IV-A), reversing the fast rotation whenever a
// joint limit (a joint would pass its limit within the next period) or a singularity (the
// task's smallest singular value falls below 0.02) stops the motion, until the fast rotation
// has been reversed N times (default 8, four back-and-forth sweeps). The direction of view
// (azimuth, elevation of §IV-A) is recorded at every step; the covered area is that of the
// convex hull of the visited (azimuth, elevation) points, and the range of rotatory motion
// of §IV-A is the widest sweep: the elevation covered between two reversals.
//   method 1: no joint-limit avoidance, rotation about the camera ray held fixed (6 rows);
//   method 2: joint-limit avoidance (eq. 9), rotation about the ray held fixed;
//   method 3: joint-limit avoidance, rotation about the ray free (controller 11, 5 rows).
// Each method runs again with sensing and model error — the ball's image position seen with
// 1 px σ Gaussian noise per axis, and the controller's kinematics (J, ball position) with
// links 2 % long — and prints
//   result errors=uv_noise_1px_links_2pct method=<m> area_deg2=<a> max_centering_error_px=<e> median_centering_error_px=<e>
// (the centring error is the true image position's distance to the goal).
//
//   03_object_observation [--out DIR] [--gain K] [--reversals N]
//     writes DIR/servo_fig9a_view_sphere.png and DIR/servo_fig9b_azimuth_elevation.png;
//     K is the joint-limit avoidance gain of methods 2 and 3 (rad/s, default 0.3).
#include <sensorimotor/servo.hpp>
#include <sensorimotor/testbed.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

namespace sm = sensorimotor;
namespace servo = sensorimotor::servo;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;

struct Setup {
  double dt = 0.01;              // control period, s (100 Hz)
  double place_time = 10.0;      // centring phase, s
  double max_time = 600.0;       // rotation phase budget, s
  int reversals = 8;             // of the fast rotation, then the run ends
  double goal_size = 110.0;      // px
  double fast_rate = 0.2;        // about j_u, rad/s
  double slow_rate = 0.02;       // about j_v, rad/s
  double singular_sigma = 0.02;  // smallest singular value of the task matrix that stops the motion
  double cornered_time = 1.0;    // a stop this soon after a reversal: the slow rotation is exhausted
  double gain = 0.3;             // joint-limit avoidance gain of methods 2 and 3, rad/s
  // Sensing and model error (0 and 1: none): Gaussian noise on the ball's image position the
  // controller sees, px (σ, per axis, every step); the link-length scale of the kinematics
  // the controller is given (its J and ball position; the world moves the true arm).
  double uv_noise_px = 0.0;
  double model_link_scale = 1.0;
  std::uint64_t noise_seed = 1;
};

struct Method {
  int id;
  const char* label;
  servo::ViewTask task;
  double joint_limit_gain;
  cv::Scalar colour;  // BGR
};

struct Run {
  std::vector<servo::ViewAngles> path;  // direction of view at every rotation step
  double max_centering_error_px = 0.0;
  std::vector<double> centering_errors_px;  // true |uv − goal| at every rotation step
  std::vector<std::size_t> sweep_starts;    // path index at each reversal of the fast rotation
  int reversals = 0;
  double duration_s = 0.0;
};

servo::ViewController::Params params_of(const Method& m) {
  servo::ViewController::Params p;
  p.task = m.task;
  p.joint_limit_gain = m.joint_limit_gain;
  p.solver.damping_band = 0.05;
  p.solver.max_damping = 0.05;
  return p;
}

// True when the command would drive a joint past its limit within the next period.
bool into_limit(const Eigen::VectorXd& q, const Eigen::VectorXd& dq, const Eigen::VectorXd& lo,
                const Eigen::VectorXd& hi, double dt) {
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    const double next = q[j] + dq[j] * dt;
    if (next > hi[j] || next < lo[j]) return true;
  }
  return false;
}

Run run_method(const Method& method, const Setup& s) {
  const sm::testbed::Arm7 arm, model(s.model_link_scale);
  std::mt19937_64 rng(s.noise_seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const Eigen::VectorXd lo = arm.lower_limits(), hi = arm.upper_limits();
  sm::testbed::SimulatedJoints joints(arm.home(), lo, hi);
  servo::ViewController controller(params_of(method), lo, hi);
  const sm::testbed::PinholeCamera& camera = arm.camera();

  servo::ViewGoal goal;
  goal.uv = camera.principal_point();
  goal.depth = s.goal_size;

  auto step = [&](const servo::ViewGoal& g) -> const servo::ViewCommand& {
    const Eigen::VectorXd q = joints.positions();
    const Eigen::Matrix<double, 6, Eigen::Dynamic> J = model.jacobian(q);
    servo::ViewObservation o;
    o.A = camera.calibration();
    o.p = model.position(q);
    o.uv = *camera.project(arm.position(q));
    if (s.uv_noise_px > 0.0) o.uv += s.uv_noise_px * Eigen::Vector2d(noise(rng), noise(rng));
    o.size = *arm.ball_image_size(q);
    return controller.step(o, g, J.topRows<3>(), J.bottomRows<3>(), q);
  };

  // Placement: centre at the goal size, orientation rates zero.
  for (double t = 0.0; t < s.place_time; t += s.dt) {
    joints.command_velocities(Eigen::VectorXd(step(goal).dq));
    joints.advance(s.dt);
  }

  // Rotation: record the direction of view relative to the initial orientation, in camera axes.
  const Eigen::Matrix3d cam_R_base = camera.cam_T_base.linear();
  const Eigen::Matrix3d cam_R_obj0 = cam_R_base * arm.pose(joints.positions()).linear();
  Run run;
  double fast = s.fast_rate, slow = s.slow_rate;
  double last_reversal = 0.0;
  bool slow_reversed = false;
  double previous_sigma = 0.0;
  for (double t = 0.0; t < s.max_time; t += s.dt) {
    goal.s_u = fast;
    goal.s_v = slow;
    const servo::ViewCommand& cmd = step(goal);
    const Eigen::VectorXd q = joints.positions();
    const Eigen::VectorXd dq = cmd.dq;
    const bool singular = cmd.sigma_min < s.singular_sigma && cmd.sigma_min < previous_sigma;
    previous_sigma = cmd.sigma_min;
    if (singular || into_limit(q, dq, lo, hi, s.dt)) {
      if (t - last_reversal < s.cornered_time) {
        if (slow_reversed) break;  // cornered in both slow directions: done
        slow = -slow;
        slow_reversed = true;
      }
      fast = -fast;
      last_reversal = t;
      run.sweep_starts.push_back(run.path.size());
      if (++run.reversals >= s.reversals) break;
      continue;  // recompute with the new rates before moving
    }
    joints.command_velocities(dq);
    joints.advance(s.dt);

    const Eigen::VectorXd q_next = joints.positions();
    const Eigen::Matrix3d cam_R_obj = cam_R_base * arm.pose(q_next).linear();
    servo::ViewAngles a = servo::view_angles(cam_R_obj * cam_R_obj0.transpose());
    if (!run.path.empty()) {  // keep elevation continuous past ±180°
      a.elevation += 2.0 * kPi * std::round((run.path.back().elevation - a.elevation) / (2.0 * kPi));
    }
    run.path.push_back(a);
    const Eigen::Vector2d uv = *camera.project(arm.position(q_next));
    run.max_centering_error_px = std::max(run.max_centering_error_px, (uv - goal.uv).norm());
    run.centering_errors_px.push_back((uv - goal.uv).norm());
    run.duration_s = t + s.dt;
  }
  return run;
}

std::vector<cv::Point2f> azimuth_elevation_deg(const Run& run) {
  std::vector<cv::Point2f> points;
  points.reserve(run.path.size());
  for (const servo::ViewAngles& a : run.path) {
    points.emplace_back(static_cast<float>(a.azimuth * kDeg), static_cast<float>(a.elevation * kDeg));
  }
  return points;
}

// Median of v (mean of the middle two for an even count), 0 for none.
double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return 0.5 * (v[(v.size() - 1) / 2] + v[v.size() / 2]);
}

// 001 §IV-A's range of rotatory motion: "the robot moved the object about the first axis until
// it came to the end of its workspace; then it changed the direction of rotation". A sweep is
// the path between two reversals (the first starts at the placed pose, the last ends with the
// run); its range is the extent of the fast rotation's angle (elevation) over it, deg.
// Returns the widest and the median sweep (sweeps without a step are skipped).
std::pair<double, double> sweep_ranges_deg(const Run& run) {
  std::vector<double> ranges;
  std::size_t begin = 0;
  for (std::size_t k = 0; k <= run.sweep_starts.size(); ++k) {
    const std::size_t end = k < run.sweep_starts.size() ? run.sweep_starts[k] : run.path.size();
    if (end > begin) {
      const auto [lo, hi] = std::minmax_element(run.path.begin() + static_cast<long>(begin), run.path.begin() + static_cast<long>(end),
                                                [](const servo::ViewAngles& a, const servo::ViewAngles& b) { return a.elevation < b.elevation; });
      ranges.push_back((hi->elevation - lo->elevation) * kDeg);
    }
    begin = std::max(begin, end);
  }
  if (ranges.empty()) return {0.0, 0.0};
  return {*std::max_element(ranges.begin(), ranges.end()), median(ranges)};
}

// Area of the convex hull of the visited (azimuth, elevation) points, deg².
double covered_area_deg2(const std::vector<cv::Point2f>& points) {
  if (points.size() < 3) return 0.0;
  std::vector<cv::Point2f> hull;
  cv::convexHull(points, hull);
  return cv::contourArea(hull);
}

void put_text(cv::Mat& img, const std::string& text, cv::Point at, double scale = 0.45) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar::all(0), 1, cv::LINE_AA);
}

void draw_legend(cv::Mat& img, const std::vector<Method>& methods, cv::Point at) {
  for (std::size_t m = 0; m < methods.size(); ++m) {
    const cv::Point key = at + cv::Point(0, 22 * static_cast<int>(m));
    cv::line(img, key, key + cv::Point(30, 0), methods[m].colour, 2, cv::LINE_AA);
    put_text(img, methods[m].label, key + cv::Point(38, 5));
  }
}

// Fig. 9 b: the direction of view in the azimuth/elevation plane, one scale on both axes.
cv::Mat plot_azimuth_elevation(const std::vector<Method>& methods, const std::vector<Run>& runs) {
  double az_lo = -10, az_hi = 10, el_lo = -10, el_hi = 10;
  for (const Run& r : runs) {
    for (const servo::ViewAngles& a : r.path) {
      az_lo = std::min(az_lo, a.azimuth * kDeg);
      az_hi = std::max(az_hi, a.azimuth * kDeg);
      el_lo = std::min(el_lo, a.elevation * kDeg);
      el_hi = std::max(el_hi, a.elevation * kDeg);
    }
  }
  const double tick = std::max(az_hi - az_lo, el_hi - el_lo) > 120 ? 30.0 : 10.0;
  az_lo = tick * std::floor(az_lo / tick);
  az_hi = tick * std::ceil(az_hi / tick);
  el_lo = tick * std::floor(el_lo / tick);
  el_hi = tick * std::ceil(el_hi / tick);
  const int left = 70, top = 60, plot_h = 520;
  const double scale = plot_h / (el_hi - el_lo);
  const int plot_w = std::max(200, cvRound(scale * (az_hi - az_lo)));
  cv::Mat img(top + plot_h + 130, std::max(left + plot_w + 30, 560), CV_8UC3, cv::Scalar::all(255));
  auto to_px = [&](double az, double el) {
    return cv::Point(cvRound(left + scale * (az - az_lo)), cvRound(top + scale * (el_hi - el)));
  };
  for (double v = az_lo; v <= az_hi + 1e-9; v += tick) {
    cv::line(img, to_px(v, el_lo), to_px(v, el_hi), cv::Scalar::all(v == 0 ? 150 : 225), 1, cv::LINE_AA);
    put_text(img, std::to_string(static_cast<int>(v)), to_px(v, el_lo) + cv::Point(-12, 20), 0.4);
  }
  for (double v = el_lo; v <= el_hi + 1e-9; v += tick) {
    cv::line(img, to_px(az_lo, v), to_px(az_hi, v), cv::Scalar::all(v == 0 ? 150 : 225), 1, cv::LINE_AA);
    put_text(img, std::to_string(static_cast<int>(v)), to_px(az_lo, v) + cv::Point(-40, 5), 0.4);
  }
  cv::rectangle(img, to_px(az_lo, el_hi), to_px(az_hi, el_lo), cv::Scalar::all(120), 1);
  for (std::size_t m = 0; m < methods.size(); ++m) {
    std::vector<cv::Point> line;
    for (const servo::ViewAngles& a : runs[m].path) line.push_back(to_px(a.azimuth * kDeg, a.elevation * kDeg));
    cv::polylines(img, line, false, methods[m].colour, 1, cv::LINE_AA);
  }
  cv::drawMarker(img, to_px(0, 0), cv::Scalar::all(0), cv::MARKER_CROSS, 12, 2);
  put_text(img, "Fig. 9 b: direction of view while rotating the object", cv::Point(10, 22), 0.55);
  put_text(img, "elevation [deg]", cv::Point(10, 46));
  put_text(img, "azimuth [deg]", cv::Point(left + plot_w / 2 - 50, top + plot_h + 45));
  draw_legend(img, methods, cv::Point(20, top + plot_h + 72));
  return img;
}

// Fig. 9 a: the direction of view on the unit sphere, orthographic view; the far side is
// drawn faint.
cv::Mat plot_view_sphere(const std::vector<Method>& methods, const std::vector<Run>& runs) {
  const int side = 620;
  cv::Mat img(side + 60, side, CV_8UC3, cv::Scalar::all(255));
  const double radius = 0.42 * side;
  const cv::Point2d centre(0.5 * side, 0.53 * side);
  // Viewer on the side of −x (positive azimuth) above the y–z plane in which elevation turns,
  // with elevation increasing upward on the screen.
  const Eigen::Vector3d eye = Eigen::Vector3d(-0.8, 0.45, 0.4).normalized();
  const Eigen::Vector3d up = (Eigen::Vector3d::UnitY() - eye.y() * eye).normalized();
  const Eigen::Vector3d right = up.cross(eye);
  auto to_px = [&](const Eigen::Vector3d& d) {
    return cv::Point(cvRound(centre.x + radius * d.dot(right)), cvRound(centre.y - radius * d.dot(up)));
  };
  auto draw_path = [&](const std::vector<Eigen::Vector3d>& path, const cv::Scalar& colour) {
    const cv::Scalar faint = 0.35 * colour + 0.65 * cv::Scalar::all(255);
    for (std::size_t k = 1; k < path.size(); ++k) {
      const bool front = path[k].dot(eye) >= 0.0 && path[k - 1].dot(eye) >= 0.0;
      cv::line(img, to_px(path[k - 1]), to_px(path[k]), front ? colour : faint, 1, cv::LINE_AA);
    }
  };
  cv::circle(img, centre, cvRound(radius), cv::Scalar(250, 242, 236), cv::FILLED, cv::LINE_AA);
  cv::circle(img, centre, cvRound(radius), cv::Scalar::all(120), 1, cv::LINE_AA);
  auto grid_curve = [&](auto direction_of) {
    std::vector<Eigen::Vector3d> curve;
    for (int k = 0; k <= 360; k += 2) curve.push_back(direction_of(k / kDeg));
    std::vector<Eigen::Vector3d> front;
    for (std::size_t k = 1; k < curve.size(); ++k) {
      if (curve[k].dot(eye) >= 0.0 && curve[k - 1].dot(eye) >= 0.0) {
        cv::line(img, to_px(curve[k - 1]), to_px(curve[k]), cv::Scalar::all(205), 1, cv::LINE_AA);
      }
    }
  };
  for (int deg = -60; deg <= 60; deg += 30) grid_curve([&](double el) { return servo::view_direction({deg / kDeg, el, 0.0}); });
  for (int deg = 0; deg < 180; deg += 30) grid_curve([&](double az) { return servo::view_direction({az, deg / kDeg, 0.0}); });
  for (std::size_t m = 0; m < methods.size(); ++m) {
    std::vector<Eigen::Vector3d> path;
    for (const servo::ViewAngles& a : runs[m].path) path.push_back(servo::view_direction(a));
    draw_path(path, methods[m].colour);
  }
  cv::drawMarker(img, to_px(Eigen::Vector3d::UnitZ()), cv::Scalar::all(0), cv::MARKER_CROSS, 12, 2);
  put_text(img, "initial view", to_px(Eigen::Vector3d::UnitZ()) + cv::Point(-100, -10));
  put_text(img, "Fig. 9 a: direction of view on the view sphere (far side faint)", cv::Point(10, 22), 0.55);
  draw_legend(img, methods, cv::Point(20, side - 10));
  return img;
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path out = ".";
  Setup setup;
  for (int i = 1; i + 1 < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--out") out = argv[i + 1];
    if (flag == "--gain") setup.gain = std::atof(argv[i + 1]);
    if (flag == "--reversals") setup.reversals = std::atoi(argv[i + 1]);
  }
  if (!(setup.gain >= 0.0) || setup.reversals < 1) {
    std::fprintf(stderr, "usage: 03_object_observation [--out DIR] [--gain K >= 0] [--reversals N >= 1]\n");
    return 2;
  }
  std::filesystem::create_directories(out);
  const double K = setup.gain;
  const std::vector<Method> methods{
      {1, "1: no joint-limit avoidance, ray rotation fixed", servo::ViewTask::depth_rotation_ray_fixed, 0.0, cv::Scalar(40, 40, 220)},
      {2, "2: joint-limit avoidance, ray rotation fixed", servo::ViewTask::depth_rotation_ray_fixed, K, cv::Scalar(30, 160, 30)},
      {3, "3: joint-limit avoidance, ray rotation free (11)", servo::ViewTask::depth_rotation, K, cv::Scalar(200, 90, 20)},
  };
  std::vector<Run> runs;
  for (const Method& m : methods) {
    runs.push_back(run_method(m, setup));
    const Run& r = runs.back();
    const std::vector<cv::Point2f> points = azimuth_elevation_deg(r);
    float az_lo = 0, az_hi = 0, el_lo = 0, el_hi = 0;
    for (const cv::Point2f& p : points) {
      az_lo = std::min(az_lo, p.x);
      az_hi = std::max(az_hi, p.x);
      el_lo = std::min(el_lo, p.y);
      el_hi = std::max(el_hi, p.y);
    }
    std::printf("method %d: %zu steps, %.1f s of rotation, %d reversals\n", m.id, r.path.size(), r.duration_s, r.reversals);
    const auto [widest, median_sweep] = sweep_ranges_deg(r);
    std::printf("result method=%d azimuth_range_deg=%.1f elevation_range_deg=%.1f area_deg2=%.0f max_centering_error_px=%.2f "
                "widest_sweep_deg=%.1f median_sweep_deg=%.1f\n",
                m.id, az_hi - az_lo, el_hi - el_lo, covered_area_deg2(points), r.max_centering_error_px, widest, median_sweep);
  }

  // The same runs with sensing and model error: the ball's image position with 1 px σ noise
  // and links 2 % long in the controller's kinematics.
  Setup noisy = setup;
  noisy.uv_noise_px = 1.0;
  noisy.model_link_scale = 1.02;
  for (const Method& m : methods) {
    const Run r = run_method(m, noisy);
    const double median_px = median(r.centering_errors_px);
    std::printf("result errors=uv_noise_1px_links_2pct method=%d area_deg2=%.0f max_centering_error_px=%.2f median_centering_error_px=%.2f\n",
                m.id, covered_area_deg2(azimuth_elevation_deg(r)), r.max_centering_error_px, median_px);
  }

  const std::filesystem::path sphere = out / "servo_fig9a_view_sphere.png";
  const std::filesystem::path plane = out / "servo_fig9b_azimuth_elevation.png";
  cv::imwrite(sphere.string(), plot_view_sphere(methods, runs));
  cv::imwrite(plane.string(), plot_azimuth_elevation(methods, runs));
  std::printf("wrote %s\nwrote %s\n", sphere.string().c_str(), plane.string().c_str());
  return 0;
}
