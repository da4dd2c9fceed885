// topomap: PanoramicCompass. unwrap() against cv::remap of the same points; rotation() against
// images rotated by a known angle (cv::warpAffine) and against the rendered arena (a robot
// turned by δ); displacement() (the warping method of visual homing) against a strip warped by
// a known δ(φ) = a + b sin φ + c cos φ, whose offset is (b, −c) in closed form, and against the
// rendered arena, where a robot moved by 0.2 m in a known direction of its own frame must read
// that direction in the image (forward at π/2 for this camera, left at π); textureless strips
// give no reading; bad input.
#include <sensorimotor/testbed/omni_arena.hpp>
#include <sensorimotor/topomap/compass.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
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

// The compass of the testbed's omnidirectional camera: its ring, 4 px inside either edge.
topo::PanoramicCompass::Params arena_params(const tb::OmniArena& arena, double max_angle) {
  topo::PanoramicCompass::Params p;
  p.image_size = arena.params().image_size;
  p.centre = {arena.camera().params().cx, arena.camera().params().cy};
  p.r_min = arena.camera().params().ring_inner + 4.0;
  p.r_max = arena.camera().params().ring_outer - 4.0;
  p.max_angle = max_angle;
  return p;
}

}  // namespace

// The strip is S(r_i, φ_j) = I(c + r_i (cos φ_j, sin φ_j)), bilinear, 0 outside the image:
// against cv::remap of the same points (which quantises them to 1/32 px and rounds to a grey
// level), within one grey level on a smooth image, for a ring inside the image and one that
// leaves it (r_max past the border).
TEST(PanoramicCompass, UnwrapSamplesTheRingsAsCvRemap) {
  cv::Mat image(120, 100, CV_8UC1);
  cv::RNG rng(5);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(image, image, cv::Size(), 3.0);
  for (const double r_max : {40.0, 70.0}) {
    topo::PanoramicCompass::Params p;
    p.image_size = image.size();
    p.centre = {47.3, 61.8};
    p.r_min = 6.5;
    p.r_max = r_max;
    p.rings = 9;
    p.bins = 200;
    topo::PanoramicCompass compass(p);
    const cv::Mat strip = compass.unwrap(image);
    ASSERT_EQ(strip.type(), CV_32FC1);
    ASSERT_EQ(strip.size(), cv::Size(200, 9));
    cv::Mat map_x(9, 200, CV_32FC1), map_y(9, 200, CV_32FC1);
    for (int i = 0; i < 9; ++i) {
      const double r = p.r_min + (p.r_max - p.r_min) * i / 8.0;
      for (int j = 0; j < 200; ++j) {
        map_x.at<float>(i, j) = static_cast<float>(p.centre.x + r * std::cos(2.0 * kPi * j / 200));
        map_y.at<float>(i, j) = static_cast<float>(p.centre.y + r * std::sin(2.0 * kPi * j / 200));
      }
    }
    cv::Mat theirs;
    cv::remap(image, theirs, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    int outside = 0, compared = 0;
    double worst = 0.0;
    for (int i = 0; i < 9; ++i) {
      for (int j = 0; j < 200; ++j) {
        const double x = map_x.at<float>(i, j), y = map_y.at<float>(i, j);
        if (x <= -1.0 || y <= -1.0 || x >= image.cols || y >= image.rows) {
          ++outside;
          EXPECT_EQ(strip.at<float>(i, j), 0.0f) << i << ", " << j;
        } else if (x >= 0.0 && y >= 0.0 && x <= image.cols - 1.0 && y <= image.rows - 1.0) {
          ++compared;
          worst = std::max(worst, std::abs(strip.at<float>(i, j) - theirs.at<unsigned char>(i, j)) * 1.0);
        }
      }
    }
    EXPECT_LE(worst, 1.0) << r_max;
    EXPECT_GT(compared, 1000) << r_max;
    if (r_max > 60.0) {
      EXPECT_GT(outside, 50);
    }
  }
}

// A textured disc rotated by β about the centre (clockwise as displayed: +φ) reads α = β.
TEST(PanoramicCompass, RecoversAKnownRotationOfTheImage) {
  cv::Mat image(120, 120, CV_8UC1);
  cv::RNG rng(3);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(image, image, cv::Size(), 2.0);
  topo::PanoramicCompass::Params p;
  p.image_size = image.size();
  p.centre = {60.0, 60.0};
  p.r_min = 10.0;
  p.r_max = 50.0;
  topo::PanoramicCompass compass(p);
  const cv::Mat reference = compass.unwrap(image);
  for (double beta_deg : {-25.0, -7.3, -0.4, 0.0, 2.6, 11.0, 30.0}) {
    cv::Mat rotated;
    // getRotationMatrix2D turns counter-clockwise as displayed for a positive angle.
    cv::warpAffine(image, rotated, cv::getRotationMatrix2D(cv::Point2f(60.0f, 60.0f), -beta_deg, 1.0), image.size(), cv::INTER_LINEAR);
    const std::optional<topo::CompassReading> r = compass.rotation(compass.unwrap(rotated), reference);
    ASSERT_TRUE(r.has_value()) << beta_deg;
    EXPECT_NEAR(r->angle * 180.0 / kPi, beta_deg, 0.25) << beta_deg;
    EXPECT_LE(r->ssd, r->unshifted_ssd + 1e-12);
  }
  // One bright bearing, φ = 0 (a Gaussian of 15° in φ), seen turned by 60°: the cost falls
  // all the way to the end of the ±34° range, so the rotation is beyond it: no answer.
  cv::Mat beacon(120, 120, CV_8UC1), turned(120, 120, CV_8UC1);
  for (int y = 0; y < 120; ++y) {
    for (int x = 0; x < 120; ++x) {
      const double phi = std::atan2(y - 60.0, x - 60.0);
      const auto lobe = [](double d) {
        const double w = std::remainder(d, 2.0 * kPi);
        return static_cast<unsigned char>(std::lround(255.0 * std::exp(-w * w / (2.0 * 0.26 * 0.26))));
      };
      beacon.at<unsigned char>(y, x) = lobe(phi);
      turned.at<unsigned char>(y, x) = lobe(phi - 60.0 * kPi / 180.0);
    }
  }
  const cv::Mat beacon_strip = compass.unwrap(beacon);
  EXPECT_FALSE(compass.rotation(compass.unwrap(turned), beacon_strip).has_value());
  const std::optional<topo::CompassReading> same = compass.rotation(beacon_strip, beacon_strip);
  ASSERT_TRUE(same.has_value());
  EXPECT_NEAR(same->angle, 0.0, 1e-9);
}

// The testbed's camera: a robot turned counter-clockwise by δ sees its image turned by α = −δ
// (the heading_sign of −1 example 07 gives the navigator).
TEST(PanoramicCompass, ARobotTurnedByDeltaReadsMinusDeltaInTheArena) {
  const tb::OmniArena arena(tb::OmniArena::small());
  topo::PanoramicCompass compass(arena_params(arena, topo::PanoramicCompass::Params{}.max_angle));
  const tb::GroundPose pose{4.0, 3.0, 0.3};
  cv::Mat a, b;
  cv::GaussianBlur(arena.render(pose, {}, 1), a, cv::Size(), 4.0);
  const cv::Mat reference = compass.unwrap(a);
  for (double delta_deg : {-20.0, -3.0, 1.0, 10.0}) {
    tb::GroundPose turned = pose;
    turned.theta += delta_deg * kPi / 180.0;
    cv::GaussianBlur(arena.render(turned, {}, 2), b, cv::Size(), 4.0);
    const std::optional<topo::CompassReading> r = compass.rotation(compass.unwrap(b), reference);
    ASSERT_TRUE(r.has_value());
    EXPECT_NEAR(r->angle * 180.0 / kPi, -delta_deg, 0.3) << delta_deg;
  }
}

TEST(PanoramicCompass, BadInput) {
  topo::PanoramicCompass::Params p;
  topo::PanoramicCompass compass(p);
  sm::test::expect_invalid_argument([&] { (void)compass.unwrap(cv::Mat(10, 10, CV_8UC1)); }, {"PanoramicCompass::unwrap", "image"}, "size");
  const cv::Mat strip = compass.unwrap(cv::Mat(166, 166, CV_8UC1, cv::Scalar(9)));
  sm::test::expect_invalid_argument([&] { (void)compass.rotation(strip, cv::Mat(3, 3, CV_32FC1)); }, {"PanoramicCompass::rotation", "reference"}, "size");
  sm::test::expect_invalid_argument([&] { (void)compass.rotation(cv::Mat(), strip); }, {"PanoramicCompass::rotation", "live"}, "empty");
  p.r_max = p.r_min;
  sm::test::expect_invalid_argument([&] { topo::PanoramicCompass{p}; }, {"PanoramicCompass::Params::validate", "r_max"}, "r_max");
  p = topo::PanoramicCompass::Params{};
  p.bins = 4;
  sm::test::expect_invalid_argument([&] { topo::PanoramicCompass{p}; }, {"PanoramicCompass::Params::validate", "bins"}, "bins");
  p = topo::PanoramicCompass::Params{};
  p.centre.x = std::nan("");
  sm::test::expect_invalid_argument([&] { topo::PanoramicCompass{p}; }, {"PanoramicCompass::Params::validate", "centre.x"}, "NaN");
}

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
  topo::PanoramicCompass compass(arena_params(arena, kPi));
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
