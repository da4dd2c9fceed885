// topomap: PanoramicCompass::displacement() (the warping method of visual homing) against a
// strip warped by a known δ(φ) = a + b sin φ + c cos φ, whose offset is (b, −c) in closed form,
// and against the rendered arena, where a robot moved by 0.2 m in a known direction of its own
// frame must read that direction in the image (forward at π/2 for this camera, left at π);
// textureless strips give no reading; bad input.
#include <sensorimotor/testbed/omni_arena.hpp>
#include <sensorimotor/topomap/compass.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <optional>
#include <vector>

namespace sm = sensorimotor;
namespace topo = sensorimotor::topomap;
namespace tb = sensorimotor::testbed;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// A smooth periodic texture of each ring: f_i(φ) = 128 + Σ_k A_k sin(k φ + ψ_ik), k = 3 … 20.
struct Texture {
  std::vector<std::vector<double>> phase;  // ring × harmonic
  explicit Texture(int rings) {
    cv::RNG rng(11);
    phase.resize(static_cast<std::size_t>(rings));
    for (auto& p : phase) {
      for (int k = 0; k < 18; ++k) p.push_back(rng.uniform(0.0, 2.0 * kPi));
    }
  }
  [[nodiscard]] double at(int ring, double phi) const {
    double v = 128.0;
    for (int k = 0; k < 18; ++k) v += 90.0 / (k + 3) * std::sin((k + 3) * phi + phase[static_cast<std::size_t>(ring)][static_cast<std::size_t>(k)]);
    return v;
  }
};

// The strip rings × bins of the texture seen from a place where a scene point of reference
// bearing φ appears at φ + δ(φ), δ = a + b sin φ + c cos φ: live(φ') = f(φ) with φ' = φ + δ(φ),
// solved for φ by fixed-point iteration (|δ'| < 1).
cv::Mat warped(const Texture& t, int rings, int bins, double a, double b, double c) {
  cv::Mat s(rings, bins, CV_32FC1);
  for (int j = 0; j < bins; ++j) {
    const double target = 2.0 * kPi * j / bins;
    double phi = target;
    for (int it = 0; it < 60; ++it) phi = target - (a + b * std::sin(phi) + c * std::cos(phi));
    for (int i = 0; i < rings; ++i) s.at<float>(i, j) = static_cast<float>(t.at(i, phi));
  }
  return s;
}

topo::PanoramicCompass::Params arena_params(const tb::OmniArena& arena) {
  topo::PanoramicCompass::Params p;
  p.image_size = arena.params().image_size;
  p.centre = {arena.camera().params().cx, arena.camera().params().cy};
  p.r_min = arena.camera().params().ring_inner + 4.0;
  p.r_max = arena.camera().params().ring_outer - 4.0;
  p.max_angle = kPi;
  return p;
}

}  // namespace

// A strip warped by δ(φ) = a + b sin φ + c cos φ reads (x, y) = (b, −c) within 3 % of |(b, c)|
// and 0.001, given the rotation a (residual 0 within 0.001 rad) or given 0.02 rad less (the
// residual then reads the 0.02 rad).
TEST(PanoramicCompass, DisplacementRecoversAKnownWarpOfTheStrip) {
  topo::PanoramicCompass::Params p;  // 16 rings × 360 bins
  topo::PanoramicCompass compass(p);
  const Texture texture(p.rings);
  const cv::Mat reference = warped(texture, p.rings, p.bins, 0.0, 0.0, 0.0);
  struct Case {
    double a, b, c;
  };
  for (const Case& k : {Case{0.0, 0.05, 0.0}, Case{0.0, 0.0, -0.04}, Case{0.1, -0.03, 0.06}, Case{-0.3, 0.08, 0.02}, Case{2.0, -0.02, -0.05}}) {
    const cv::Mat live = warped(texture, p.rings, p.bins, k.a, k.b, k.c);
    const double size = std::hypot(k.b, k.c);
    for (const double given : {k.a, k.a - 0.02}) {
      const std::optional<topo::DisplacementReading> d = compass.displacement(live, reference, given);
      ASSERT_TRUE(d.has_value()) << k.a << " " << k.b << " " << k.c;
      EXPECT_NEAR(d->x, k.b, 0.03 * size + 0.001) << k.a << " " << k.b << " " << k.c;
      EXPECT_NEAR(d->y, -k.c, 0.03 * size + 0.001) << k.a << " " << k.b << " " << k.c;
      EXPECT_NEAR(d->rotation, k.a - given, 0.001) << k.a << " " << k.b << " " << k.c;
      EXPECT_GE(d->sectors, 6);
    }
  }
  // The strip against itself: no offset, up to the parabola's sub-bin bias (the costs either
  // side of the exact minimum differ where the texture is not symmetric).
  const std::optional<topo::DisplacementReading> same = compass.displacement(reference, reference, 0.0);
  ASSERT_TRUE(same.has_value());
  EXPECT_NEAR(same->x, 0.0, 1e-4);
  EXPECT_NEAR(same->y, 0.0, 1e-4);
}

// In the arena: the robot at a node's place, then moved 0.2 m in each of 8 directions of its
// own frame (β counter-clockwise from forward) and turned by 0.1 rad. The reading's direction
// is the image angle π/2 + β within 25° (the warping method takes the scene's depth equal in
// every direction; the room's walls are 1.2 to 6 m away), at three places of the room.
TEST(PanoramicCompass, DisplacementPointsWhereTheRobotMovedInTheArena) {
  const tb::OmniArena arena(tb::OmniArena::small());
  topo::PanoramicCompass compass(arena_params(arena));
  cv::Mat a, b;
  for (const tb::GroundPose& pose : {tb::GroundPose{4.0, 3.0, 0.3}, tb::GroundPose{1.5, 1.2, -kPi / 2}, tb::GroundPose{2.7, 4.4, 0.0}}) {
    cv::GaussianBlur(arena.render(pose, {}, 1), a, cv::Size(), 4.0);
    const cv::Mat reference = compass.unwrap(a);
    // The robot's forward axis (−sin θ, cos θ) and its left (−cos θ, −sin θ).
    const double fx = -std::sin(pose.theta), fy = std::cos(pose.theta), lx = -std::cos(pose.theta), ly = -std::sin(pose.theta);
    for (int k = 0; k < 8; ++k) {
      const double beta = k * kPi / 4.0;
      tb::GroundPose moved = pose;
      moved.x += 0.2 * (std::cos(beta) * fx + std::sin(beta) * lx);
      moved.y += 0.2 * (std::cos(beta) * fy + std::sin(beta) * ly);
      moved.theta += 0.1;
      cv::GaussianBlur(arena.render(moved, {}, 2), b, cv::Size(), 4.0);
      const cv::Mat live = compass.unwrap(b);
      const std::optional<topo::CompassReading> r = compass.rotation(live, reference);
      ASSERT_TRUE(r.has_value());
      const std::optional<topo::DisplacementReading> d = compass.displacement(live, reference, r->angle);
      ASSERT_TRUE(d.has_value()) << beta / kDeg;
      const double error = std::remainder(std::atan2(d->y, d->x) - (kPi / 2 + beta), 2.0 * kPi);
      EXPECT_LT(std::abs(error), 25.0 * kDeg) << "at (" << pose.x << ", " << pose.y << ") moved toward " << beta / kDeg << " deg";
      EXPECT_GT(std::hypot(d->x, d->y), 0.02);
    }
  }
}

// A textureless strip has no sector with a minimum: no reading; nor do strips too short for
// six sectors of four bins.
TEST(PanoramicCompass, NoDisplacementWithoutTexture) {
  topo::PanoramicCompass::Params p;
  topo::PanoramicCompass compass(p);
  const cv::Mat flat(p.rings, p.bins, CV_32FC1, cv::Scalar(90.0f));
  EXPECT_FALSE(compass.displacement(flat, flat, 0.0).has_value());
  p.bins = 20;  // 5 sectors of 4 bins
  topo::PanoramicCompass narrow(p);
  const Texture texture(p.rings);
  const cv::Mat s = warped(texture, p.rings, p.bins, 0.0, 0.0, 0.0);
  EXPECT_FALSE(narrow.displacement(s, s, 0.0).has_value());
}

TEST(PanoramicCompass, DisplacementBadInput) {
  topo::PanoramicCompass::Params p;
  topo::PanoramicCompass compass(p);
  const cv::Mat strip(p.rings, p.bins, CV_32FC1, cv::Scalar(9.0f));
  sm::test::expect_invalid_argument([&] { (void)compass.displacement(strip, cv::Mat(3, 3, CV_32FC1), 0.0); },
                                    {"PanoramicCompass::displacement", "reference"}, "size");
  sm::test::expect_invalid_argument([&] { (void)compass.displacement(cv::Mat(), strip, 0.0); }, {"PanoramicCompass::displacement", "live"},
                                    "empty");
  sm::test::expect_invalid_argument([&] { (void)compass.displacement(strip, strip, std::nan("")); },
                                    {"PanoramicCompass::displacement", "angle"}, "NaN");
  cv::Mat hot = strip.clone();
  hot.at<float>(2, 7) = 300.0f;
  sm::test::expect_invalid_argument([&] { (void)compass.displacement(hot, strip, 0.0); }, {"PanoramicCompass::displacement", "live"},
                                    "300");
  p.sectors = 5;
  sm::test::expect_invalid_argument([&] { topo::PanoramicCompass{p}; }, {"PanoramicCompass::Params::validate", "sectors"}, "5");
  p = topo::PanoramicCompass::Params{};
  p.bands = 0;
  sm::test::expect_invalid_argument([&] { topo::PanoramicCompass{p}; }, {"PanoramicCompass::Params::validate", "bands"}, "0");
  p = topo::PanoramicCompass::Params{};
  p.max_sector_shift = 1.0;
  sm::test::expect_invalid_argument([&] { topo::PanoramicCompass{p}; }, {"PanoramicCompass::Params::validate", "max_sector_shift"}, "1");
  p.max_sector_shift = std::numeric_limits<double>::infinity();
  sm::test::expect_invalid_argument([&] { topo::PanoramicCompass{p}; }, {"PanoramicCompass::Params::validate", "max_sector_shift"}, "inf");
}
