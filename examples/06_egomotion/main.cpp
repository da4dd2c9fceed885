// 06_egomotion: 003 §2 Table 1 and Fig. 7-9 on the rendered omnidirectional arena.
//
// For every seed (an arena with its own textures and its own 608 movements): each movement
// renders the frame at its start and the frame one interval later (seeded noise, motion
// blur), tracks Lucas-Kanade flow inside the mirror's ring (FlowTracker), remaps it to the
// sphere at the tracks' midpoints (to_sphere, eq. 3) and estimates (T, ω_z) with the planar
// Bruss-Horn estimator (eq. 5). The nominal motion is the commanded (v, ω): T = (0, sign v),
// ω_z = ω. The same flow goes to the peer, cv::findEssentialMat (RANSAC) + cv::recoverPose
// on the rays of the forward hemisphere seen through a virtual pinhole.
//
//   06_egomotion [--seeds A-B] [--movements N] [--small] [--grid PX] [--window PX] [--out DIR]
//
// Prints one `result seed=…` line per seed, one `result case=…` line per Table 1 case, and
// the overall `result movements=…` line; writes Fig. 7 (egomotion_fig7_flow.png) and the
// error histograms of Fig. 8-9 (egomotion_fig8_translation_errors.png,
// egomotion_fig9_rotation_errors.png) into DIR.
#include <sensorimotor/egomotion.hpp>
#include <sensorimotor/testbed/omni_arena.hpp>
#include <sensorimotor/testbed/plot.hpp>
#include <sensorimotor/testbed/seeds.hpp>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace ego = sensorimotor::egomotion;
namespace tb = sensorimotor::testbed;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;

struct Outcome {
  tb::OmniMovement::Kind kind;
  double nominal_v, nominal_omega;          // m/s, rad/s
  double e_t, e_w;                          // deg, deg/s (ours)
  double peer_e_t, peer_e_w;                // deg, deg/s (the essential-matrix peer)
  double T_x, T_y, omega;                   // our estimate (omega in rad/s)
  ego::EgomotionStatus status;
  std::size_t vectors;
};

// Angle (deg) between two planar directions.
double angle_deg(double ax, double ay, double bx, double by) {
  return std::abs(std::atan2(ax * by - ay * bx, ax * bx + ay * by)) * kDeg;
}

// The peer: rays of the forward hemisphere (robot +Y) through a virtual pinhole with axis +Y,
// x_p = X, y_p = −Z; essential matrix by RANSAC, pose by recoverPose. Returns false when
// OpenCV finds no pose. T is the chord of the camera centres, turned by −ψ/2 into the frame
// half-way between the two (where the commanded heading is (0, 1)), ψ the rotation angle.
bool peer_estimate(const ego::UnifiedCamera& camera, const ego::ImageFlow& flow, double dt, double& T_x, double& T_y,
                   double& omega) {
  std::vector<cv::Point2d> a, b;
  const double min_cos = std::cos(75.0 / kDeg);
  for (std::size_t i = 0; i < flow.size(); ++i) {
    const Eigen::Vector2d x(flow.points[i].x, flow.points[i].y), f(flow.flows[i].x, flow.flows[i].y);
    const Eigen::Vector3d P0 = camera.back_project(x), P1 = camera.back_project(x + f);
    if (P0.y() < min_cos || P1.y() < min_cos) continue;
    a.emplace_back(P0.x() / P0.y(), -P0.z() / P0.y());
    b.emplace_back(P1.x() / P1.y(), -P1.z() / P1.y());
  }
  if (a.size() < 8) return false;
  cv::Mat mask;
  const cv::Mat E = cv::findEssentialMat(a, b, 1.0, cv::Point2d(0, 0), cv::RANSAC, 0.999, 0.004, mask);
  if (E.rows != 3 || E.cols != 3) return false;
  cv::Mat R, t;
  if (cv::recoverPose(E, a, b, R, t, 1.0, cv::Point2d(0, 0), mask) <= 0) return false;
  // Pinhole (x_p, y_p, z_p) = robot (X, −Z, Y): robot = M pinhole.
  const cv::Matx33d M(1, 0, 0, 0, 0, 1, 0, -1, 0);
  const cv::Matx33d R_robot = M * cv::Matx33d(R) * M.t();
  const cv::Vec3d centre = M * (-(cv::Matx33d(R).t() * cv::Vec3d(t)));  // camera 1 in camera 0, robot frame
  // p₁ = R p₀ + t with R = rot(z, −ψ) for a robot turning by ψ.
  const double psi = -std::atan2(R_robot(1, 0), R_robot(0, 0));
  const double c = std::cos(-psi / 2), s = std::sin(-psi / 2);
  T_x = c * centre[0] - s * centre[1];
  T_y = s * centre[0] + c * centre[1];
  omega = psi / dt;
  return true;
}

cv::Mat to_bgr(const cv::Mat& gray) {
  cv::Mat out;
  cv::cvtColor(gray, out, cv::COLOR_GRAY2BGR);
  return out;
}

// Fig. 7: the image with its flow, and the hemispherical flow seen from above (x right,
// y forward up the page) with T̂ and ω̂ in the middle.
cv::Mat fig7_panel(const cv::Mat& image, const ego::ImageFlow& flow, const ego::SphereFlow& sphere,
                   const ego::Egomotion& r, const std::string& title) {
  cv::Mat left = to_bgr(image);
  cv::resize(left, left, cv::Size(400, 400), 0, 0, cv::INTER_NEAREST);
  const double k = 400.0 / image.cols;
  for (std::size_t i = 0; i < flow.size(); i += 2) {
    const cv::Point2f p = flow.points[i] * k, q = (flow.points[i] + 3.0f * flow.flows[i]) * k;
    cv::arrowedLine(left, p, q, cv::Scalar(0, 200, 255), 1, cv::LINE_AA, 0, 0.3);
  }
  cv::Mat right(400, 400, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::circle(right, {200, 200}, 190, cv::Scalar(200, 200, 200), 1, cv::LINE_AA);
  double typical = 1e-12;
  for (const auto& U : sphere.velocities) typical = std::max(typical, U.norm());
  for (std::size_t i = 0; i < sphere.size(); i += 2) {
    const Eigen::Vector3d& P = sphere.points[i];
    const Eigen::Vector3d Q = P + sphere.velocities[i] * (0.08 / typical);
    const cv::Point2d p(200 + 190 * P.x(), 200 - 190 * P.y()), q(200 + 190 * Q.x(), 200 - 190 * Q.y());
    cv::arrowedLine(right, p, q, P.z() < 0 ? cv::Scalar(160, 90, 0) : cv::Scalar(0, 120, 0), 1, cv::LINE_AA, 0, 0.3);
  }
  if (r.translating()) {
    cv::arrowedLine(right, {200, 200}, cv::Point2d(200 + 80 * r.T.x(), 200 - 80 * r.T.y()), cv::Scalar(0, 0, 255), 3,
                    cv::LINE_AA, 0, 0.2);
  }
  char text[160];
  std::snprintf(text, sizeof text, "T=(%.4f, %.4f)  w_z=%.3f deg/s", r.T.x(), r.T.y(), r.Omega.z() * kDeg);
  cv::putText(right, text, {10, 390}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(left, title, {10, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  cv::Mat out;
  cv::hconcat(left, right, out);
  cv::resize(out, out, cv::Size(), 0.75, 0.75, cv::INTER_AREA);
  return out;
}

// Histogram of `values` in bins of `width` up to `top` (the last bin holds everything above).
tb::Series histogram(const std::vector<double>& values, double width, double top, const std::string& label, cv::Scalar colour) {
  const int bins = static_cast<int>(std::ceil(top / width));
  std::vector<double> counts(static_cast<std::size_t>(bins), 0.0);
  for (double v : values) counts[static_cast<std::size_t>(std::clamp(static_cast<int>(v / width), 0, bins - 1))] += 1.0;
  tb::Series s;
  s.label = label;
  s.colour = colour;
  for (int i = 0; i < bins; ++i) {
    s.points.emplace_back(i * width, counts[static_cast<std::size_t>(i)]);
    s.points.emplace_back((i + 1) * width, counts[static_cast<std::size_t>(i)]);
  }
  return s;
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

double maximum(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

const char* kind_name(tb::OmniMovement::Kind kind) {
  switch (kind) {
    case tb::OmniMovement::Kind::translation: return "translation";
    case tb::OmniMovement::Kind::rotation: return "rotation";
    default: return "combined";
  }
}

}  // namespace

int main(int argc, char** argv) {
  long first_seed = 1, last_seed = 5;
  std::size_t count = 608;
  bool small = false;
  std::string out_dir = ".";
  ego::FlowTracker::Params tracking;
  tracking.window = 11;  // tuned on the default seeds: smaller windows straddle fewer depth edges
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--seeds" && i + 1 < argc) {
      const std::optional<tb::SeedRange> range = tb::seeds_option("06_egomotion", argv[++i]);
      if (!range) return 2;
      first_seed = range->first;
      last_seed = range->last;
    } else if (arg == "--movements" && i + 1 < argc) {
      count = static_cast<std::size_t>(std::stoul(argv[++i]));
    } else if (arg == "--grid" && i + 1 < argc) {
      tracking.grid_step = std::atoi(argv[++i]);
    } else if (arg == "--window" && i + 1 < argc) {
      tracking.window = std::atoi(argv[++i]);
    } else if (arg == "--small") {
      small = true;
    } else if (arg == "--out" && i + 1 < argc) {
      out_dir = argv[++i];
    } else {
      std::fprintf(stderr, "usage: 06_egomotion [--seeds A-B] [--movements N] [--small] [--grid PX] [--window PX] [--out DIR]\n");
      return 2;
    }
  }
  if (count < 3) {
    std::fprintf(stderr, "06_egomotion: --movements must be at least 3\n");
    return 2;
  }
  std::filesystem::create_directories(out_dir);

  std::vector<Outcome> all;
  std::vector<cv::Mat> fig7(3);
  int failures = 0;
  for (long seed = first_seed; seed <= last_seed; ++seed) {
    tb::OmniArena::Params ap = small ? tb::OmniArena::small() : tb::OmniArena::Params{};
    ap.seed = static_cast<std::uint64_t>(seed);
    const tb::OmniArena arena(ap);
    const ego::UnifiedCamera& camera = arena.camera();
    ego::FlowTracker tracker(camera, tracking);
    ego::EgomotionEstimator::Params ep;
    ep.mode = ego::EgomotionEstimator::Mode::planar;
    ego::EgomotionEstimator estimator(ep);
    ego::SphereFlow sphere;
    ego::Egomotion r;
    cv::Mat prev, next;
    std::vector<Outcome> outcomes;
    const std::vector<tb::OmniMovement> movements = tb::omni_movements(arena, count, static_cast<std::uint64_t>(seed));
    for (std::size_t i = 0; i < movements.size(); ++i) {
      const tb::OmniMovement& m = movements[i];
      const std::uint64_t frame = (static_cast<std::uint64_t>(seed) << 32) + 2 * i;
      arena.render(m.start, m.velocity, frame, prev);
      arena.render(tb::advance(m.start, m.velocity, m.dt), m.velocity, frame + 1, next);
      const ego::ImageFlow& flow = tracker.track(prev, next);
      ego::to_sphere(camera, flow.points, flow.flows, sphere, m.dt);
      estimator.estimate(sphere, r);

      Outcome o{};
      o.kind = m.kind;
      o.nominal_v = m.velocity.v;
      o.nominal_omega = m.velocity.omega;
      o.status = r.status;
      o.vectors = flow.size();
      o.T_x = r.T.x();
      o.T_y = r.T.y();
      o.omega = r.Omega.z();
      const bool moving = m.velocity.v != 0.0;
      const double ny = m.velocity.v > 0 ? 1.0 : -1.0;
      if (moving) {
        o.e_t = r.translating() ? angle_deg(r.T.x(), r.T.y(), 0.0, ny) : 90.0;
      } else {
        o.e_t = r.translating() ? 90.0 : 0.0;
      }
      o.e_w = std::abs(r.Omega.z() - m.velocity.omega) * kDeg;
      double px = 0.0, py = 0.0, pw = 0.0;
      const bool peer_ok = peer_estimate(camera, flow, m.dt, px, py, pw);
      o.peer_e_t = moving ? (peer_ok ? angle_deg(px, py, 0.0, ny) : 90.0) : 0.0;
      o.peer_e_w = std::abs((peer_ok ? pw : 0.0) - m.velocity.omega) * kDeg;
      outcomes.push_back(o);
      const int k = static_cast<int>(m.kind);
      if (seed == first_seed && fig7[static_cast<std::size_t>(k)].empty()) {
        fig7[static_cast<std::size_t>(k)] = fig7_panel(prev, flow, sphere, r, std::string("(") + "abc"[k] + ") " + kind_name(m.kind));
      }
    }
    std::vector<double> et, ew, pt, pew, et_moving, pt_moving;
    int missed_rotation = 0, missed_translation = 0;
    for (const auto& o : outcomes) {
      et.push_back(o.e_t);
      ew.push_back(o.e_w);
      pt.push_back(o.peer_e_t);
      pew.push_back(o.peer_e_w);
      if (o.nominal_v != 0.0) {
        et_moving.push_back(o.e_t);
        pt_moving.push_back(o.peer_e_t);
        missed_translation += o.status != ego::EgomotionStatus::ok;
      } else {
        missed_rotation += o.status != ego::EgomotionStatus::rotation_only;
      }
    }
    std::printf("result seed=%ld movements=%zu mean_translation_error_deg=%.3f mean_rotation_error_deg_s=%.3f "
                "max_translation_error_deg=%.3f max_rotation_error_deg_s=%.3f translating_mean_translation_error_deg=%.3f "
                "peer_mean_translation_error_deg=%.3f peer_translating_mean_translation_error_deg=%.3f "
                "peer_mean_rotation_error_deg_s=%.3f missed_rotations=%d missed_translations=%d\n",
                seed, outcomes.size(), mean(et), mean(ew), maximum(et), maximum(ew), mean(et_moving), mean(pt),
                mean(pt_moving), mean(pew), missed_rotation, missed_translation);
    std::fflush(stdout);
    all.insert(all.end(), outcomes.begin(), outcomes.end());
  }

  // Table 1: one line per case, over every seed.
  for (int k = 0; k < 3; ++k) {
    std::vector<double> et, ew, pt;
    double tx = 0, ty = 0, w = 0, nw = 0, nt = 0;
    for (const auto& o : all) {
      if (static_cast<int>(o.kind) != k) continue;
      et.push_back(o.e_t);
      ew.push_back(o.e_w);
      pt.push_back(o.peer_e_t);
      // Estimates folded to a forward, left-turning nominal so that they average.
      const double sv = o.nominal_v < 0 ? -1.0 : 1.0, sw = o.nominal_omega < 0 ? -1.0 : 1.0;
      tx += o.T_x * sv;
      ty += o.T_y * sv;
      w += o.omega * sw * kDeg;
      nw += std::abs(o.nominal_omega) * kDeg;
      nt += o.nominal_v != 0.0;
    }
    const double n = static_cast<double>(et.size());
    std::printf("result case=%c kind=%s movements=%zu nominal_T=(0,%.0f) mean_nominal_omega_deg_s=%.4f "
                "mean_estimate_T=(%.4f,%.4f) mean_estimate_omega_deg_s=%.4f mean_translation_error_deg=%.3f "
                "mean_rotation_error_deg_s=%.3f peer_mean_translation_error_deg=%.3f\n",
                "abc"[k], kind_name(static_cast<tb::OmniMovement::Kind>(k)), et.size(), nt > 0 ? 1.0 : 0.0, nw / n, tx / n,
                ty / n, w / n, mean(et), mean(ew), mean(pt));
  }
  std::vector<double> et, ew, pt, pew, et_moving, pt_moving;
  int missed = 0;
  for (const auto& o : all) {
    et.push_back(o.e_t);
    ew.push_back(o.e_w);
    pt.push_back(o.peer_e_t);
    pew.push_back(o.peer_e_w);
    if (o.nominal_v != 0.0) {
      et_moving.push_back(o.e_t);
      pt_moving.push_back(o.peer_e_t);
      missed += o.status != ego::EgomotionStatus::ok;
    } else {
      missed += o.status != ego::EgomotionStatus::rotation_only;
    }
  }
  std::printf("result movements=%zu seeds=%ld-%ld mean_translation_error_deg=%.3f mean_rotation_error_deg_s=%.3f "
              "max_translation_error_deg=%.3f max_rotation_error_deg_s=%.3f translating_mean_translation_error_deg=%.3f "
              "peer_mean_translation_error_deg=%.3f peer_translating_mean_translation_error_deg=%.3f "
              "peer_mean_rotation_error_deg_s=%.3f misclassified=%d\n",
              all.size(), first_seed, last_seed, mean(et), mean(ew), maximum(et), maximum(ew), mean(et_moving), mean(pt),
              mean(pt_moving), mean(pew), missed);

  // Fig. 7-9.
  std::vector<cv::Mat> panels;
  for (const auto& p : fig7) {
    if (!p.empty()) panels.push_back(p);
  }
  cv::Mat fig7_image;
  if (!panels.empty()) cv::vconcat(panels, fig7_image);
  if (!fig7_image.empty() && !cv::imwrite(out_dir + "/egomotion_fig7_flow.png", fig7_image)) ++failures;
  tb::LinePlot fig8;
  fig8.title = "Fig. 8: errors on the direction of translation (translating movements)";
  fig8.x_label = "error (deg)";
  fig8.y_label = "movements";
  fig8.series.push_back(histogram(et_moving, 0.1, 4.0, "Bruss-Horn, planar", tb::palette(0)));
  fig8.series.push_back(histogram(pt_moving, 0.1, 4.0, "essential matrix peer", tb::palette(1)));
  if (!cv::imwrite(out_dir + "/egomotion_fig8_translation_errors.png", fig8.render())) ++failures;
  tb::LinePlot fig9;
  fig9.title = "Fig. 9: errors on the angular velocity (all movements)";
  fig9.x_label = "error (deg/s)";
  fig9.y_label = "movements";
  fig9.series.push_back(histogram(ew, 0.02, 1.0, "Bruss-Horn, planar", tb::palette(0)));
  fig9.series.push_back(histogram(pew, 0.02, 1.0, "essential matrix peer", tb::palette(1)));
  if (!cv::imwrite(out_dir + "/egomotion_fig9_rotation_errors.png", fig9.render())) ++failures;
  if (failures > 0) std::fprintf(stderr, "06_egomotion: could not write the figures into %s\n", out_dir.c_str());
  return failures > 0 ? 1 : 0;
}
