// Fuzz target: sensorimotor::topomap::PanoramicCompass (topomap/compass.hpp): fuzzed Params (some
// invalid), unwrap() on fuzzed images (sometimes of another type or size, sometimes views), and
// rotation() on strips from unwrap() of an image and of a rotated, shifted, re-lit or unrelated
// one, on a strip circularly shifted by a known number of bins, on a strip and itself, and on
// fuzzed strips (of other sizes or types, or with values outside the grey levels); displacement()
// on the same pairs with their compass angle, a fuzzed or a non-finite one.
//
// Contract: InvalidArgument naming the function called (PanoramicCompass::Params::validate,
// PanoramicCompass::unwrap, PanoramicCompass::rotation), thrown exactly on invalid Params, an
// image that is not CV_8UC1 of image_size, a strip that is not CV_32FC1 rings × bins (or holds a
// value outside [0, 255]); or: the strip is CV_32FC1 rings × bins with values in [0, 255], the
// same into a reused strip; a reading's angle is finite with |angle| <= max_angle + 2π / bins,
// ssd and unshifted_ssd in [0, 1], ssd <= unshifted_ssd; rotation(s, s) is angle 0 (within 1e-9 rad: the strips are floats) with ssd 0
// unless s repeats under a shift of at most max_shift bins (then the lowest such shift's cost, 0,
// comes first); a strip shifted by k bins (|k| < max_shift, not periodic) reads k bins;
// displacement() throws exactly on the strips rotation() refuses or a non-finite angle (naming
// PanoramicCompass::displacement), and a reading is finite with 6 to bands × sectors sector
// shifts, displacement(s, s, 0) included.

#include "fuzz_support.hpp"

#include <sensorimotor/topomap/compass.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

namespace fz = sensorimotor::fuzz;
namespace topo = sensorimotor::topomap;

namespace {

constexpr double kPi = 3.14159265358979323846;

// The strip circularly shifted by k bins: out(i, j) = s(i, j − k).
cv::Mat shifted(const cv::Mat& s, int k) {
  cv::Mat out(s.size(), s.type());
  const int bins = s.cols;
  for (int i = 0; i < s.rows; ++i) {
    for (int j = 0; j < bins; ++j) out.at<float>(i, j) = s.at<float>(i, (((j - k) % bins) + bins) % bins);
  }
  return out;
}

// The least shift in [1, max_shift] under which the strip repeats, 0 when none.
int period(const cv::Mat& s, int max_shift) {
  for (int k = 1; k <= max_shift; ++k) {
    if (fz::same_pixels(shifted(s, k), s)) return k;
  }
  return 0;
}

int max_shift_of(const topo::PanoramicCompass::Params& p) {
  return std::max(1, std::min(p.bins / 2, static_cast<int>(std::floor(p.max_angle * p.bins / (2.0 * kPi)))));
}

void check_strip(const cv::Mat& s, const topo::PanoramicCompass::Params& p) {
  fz::require(s.type() == CV_32FC1 && s.rows == p.rings && s.cols == p.bins, "a strip is CV_32FC1 rings x bins");
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(s, &lo, &hi);
  fz::require(cv::checkRange(s) && lo >= 0.0 && hi <= 255.0, "strip values in [0, 255]");
}

void check_reading(const std::optional<topo::CompassReading>& r, const topo::PanoramicCompass::Params& p) {
  if (!r) return;
  fz::require(std::isfinite(r->angle) && std::abs(r->angle) <= p.max_angle + 2.0 * kPi / p.bins + 1e-12,
              "the angle is finite, within max_angle + one bin", fz::text(r->angle));
  fz::require(r->ssd >= 0.0 && r->ssd <= 1.0, "ssd in [0, 1]", fz::text(r->ssd));
  fz::require(r->unshifted_ssd >= 0.0 && r->unshifted_ssd <= 1.0, "unshifted_ssd in [0, 1]", fz::text(r->unshifted_ssd));
  fz::require(r->ssd <= r->unshifted_ssd + 1e-12, "ssd <= unshifted_ssd");
}

void check_displacement(const std::optional<topo::DisplacementReading>& d, const topo::PanoramicCompass::Params& p) {
  if (!d) return;
  fz::require(std::isfinite(d->x) && std::isfinite(d->y) && std::isfinite(d->rotation), "a displacement is finite",
              fz::text(d->x) + ", " + fz::text(d->y) + ", " + fz::text(d->rotation));
  const int most = std::min(p.bands, p.rings) * std::min(p.sectors, p.bins / 4);
  fz::require(d->sectors >= 6 && d->sectors <= most, "a displacement fits 6 to bands x sectors sector shifts", std::to_string(d->sectors));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  topo::PanoramicCompass::Params p;
  if (in.chance(220)) {
    p.image_size = cv::Size(in.integer(1, 48), in.integer(1, 48));
    p.centre = cv::Point2d(in.finite(-4.0, p.image_size.width + 4.0), in.finite(-4.0, p.image_size.height + 4.0));
    p.r_min = in.finite(0.1, 20.0);
    p.r_max = p.r_min + in.finite(1e-3, 30.0);
    p.rings = in.integer(1, 8);
    p.bins = in.integer(8, 96);
    p.max_angle = in.finite(1e-3, kPi);
  } else {
    p.image_size = cv::Size(in.count_int(1, 48), in.count_int(1, 48));
    p.centre = cv::Point2d(in.number(0.0, 48.0), in.number(0.0, 48.0));
    p.r_min = in.number(0.0, 20.0);
    p.r_max = in.number(0.0, 50.0);
    p.rings = in.count_int(1, 8);
    p.bins = in.count_int(8, 96);
    p.max_angle = in.number(0.0, kPi);
  }
  std::optional<topo::PanoramicCompass> compass;
  if (!fz::attempt([&] { compass.emplace(p); }, {"PanoramicCompass::Params::validate"})) return 0;
  // Keep the work per input small: validate() accepts up to 4096 × 4096 images and 256 × 4096 strips.
  if (static_cast<long long>(p.image_size.area()) > 64 * 64 || static_cast<long long>(p.rings) * p.bins > 16 * 512) return 0;
  const int max_shift = max_shift_of(p);

  // unwrap() on a fuzzed image.
  const int type = in.image_type(CV_8UC1);
  const cv::Size image_size = in.chance(16) ? cv::Size(in.integer(0, 50), in.integer(0, 50)) : p.image_size;
  const cv::Mat image = in.image(type, image_size);
  const bool good_image = !image.empty() && image.type() == CV_8UC1 && image.size() == p.image_size;
  cv::Mat reference;
  const bool ok = fz::attempt([&] { reference = compass->unwrap(image); }, {"PanoramicCompass::unwrap"});
  fz::require(ok == good_image, "unwrap() throws exactly on an image that is not CV_8UC1 of image_size");
  if (!ok) return 0;
  check_strip(reference, p);
  cv::Mat reused(p.rings, p.bins, CV_32FC1, cv::Scalar(7.0));
  const uchar* reused_data = reused.data;
  compass->unwrap(image, reused);
  fz::require(reused.data == reused_data && fz::same_pixels(reused, reference), "unwrap() into a strip of the right size reuses it");

  // A strip against itself.
  {
    const std::optional<topo::CompassReading> r = compass->rotation(reference, reference);
    check_reading(r, p);
    check_displacement(compass->displacement(reference, reference, 0.0), p);
    const int k = period(reference, max_shift);
    // The strips are bilinear floats, so the costs at ±1 bin sum the same squares in other
    // orders and the parabola's offset can be a rounding away from 0: angles within 1e-9 rad.
    if (k == 0) {
      fz::require(r.has_value() && std::abs(r->angle) <= 1e-9 && r->ssd == 0.0 && r->unshifted_ssd == 0.0,
                  "rotation(s, s) of a strip that repeats under no shift up to max_shift is 0", r ? fz::text(r->angle) : "nothing");
    } else if (k < max_shift) {
      // The lowest shift −k·m >= −max_shift of cost 0 comes first.
      const int first = -(max_shift / k) * k;
      if (first == -max_shift) {
        fz::require(!r.has_value(), "a strip periodic at the range's end reads nothing");
      } else {
        fz::require(r.has_value() && r->ssd == 0.0 && std::abs(r->angle - 2.0 * kPi * first / p.bins) <= 1e-9,
                    "a periodic strip reads its lowest zero-cost shift", r ? fz::text(r->angle) : "nothing");
      }
    }
  }

  // A known circular shift.
  {
    const int k = in.integer(-max_shift, max_shift);
    const cv::Mat live = shifted(reference, k);
    const std::optional<topo::CompassReading> r = compass->rotation(live, reference);
    check_reading(r, p);
    if (period(reference, std::min(p.bins - 1, 2 * max_shift + 1)) == 0 && std::abs(k) < max_shift) {
      fz::require(r.has_value() && r->ssd == 0.0 && fz::near(r->angle, 2.0 * kPi * k / p.bins, 1e-9),
                  "a strip shifted by k bins reads k bins", std::to_string(k) + " bins, read " + (r ? fz::text(r->angle) : "nothing"));
    }
  }

  // A second image: rotated, shifted, re-lit or unrelated.
  cv::Mat second_live;
  {
    cv::Mat second;
    const int mode = in.integer(0, 3);
    if (mode == 0) {
      const cv::Point2f c(static_cast<float>(p.centre.x), static_cast<float>(p.centre.y));
      cv::warpAffine(image, second, cv::getRotationMatrix2D(c, in.finite(-40.0, 40.0), 1.0), image.size());
    } else if (mode == 1) {
      const cv::Matx23d M(1, 0, in.finite(-3.0, 3.0), 0, 1, in.finite(-3.0, 3.0));
      cv::warpAffine(image, second, M, image.size());
    } else if (mode == 2) {
      cv::add(image, cv::Scalar(in.integer(0, 60)), second);
    } else {
      second = in.image(CV_8UC1, p.image_size);
    }
    const cv::Mat live = compass->unwrap(second);
    check_strip(live, p);
    const std::optional<topo::CompassReading> r = compass->rotation(live, reference);
    check_reading(r, p);
    check_reading(compass->rotation(reference, live), p);
    check_displacement(compass->displacement(live, reference, r ? r->angle : 1e6), p);
    second_live = live;
  }

  // Fuzzed strips: other sizes and types, values outside the grey levels.
  for (int t = 0; t < 3; ++t) {
    const int strip_type = in.image_type(CV_32FC1);
    const cv::Size strip_size = in.chance(24) ? cv::Size(in.integer(0, 100), in.integer(0, 10)) : cv::Size(p.bins, p.rings);
    cv::Mat strip;
    bool grey = true;
    if (strip_type == CV_32FC1 && strip_size == cv::Size(p.bins, p.rings) && in.boolean()) {
      strip.create(strip_size, CV_32FC1);
      for (int i = 0; i < strip.rows; ++i) {
        for (int j = 0; j < strip.cols; ++j) {
          const float v = in.chance(8) ? in.number_f(-10.0f, 300.0f) : static_cast<float>(in.integer(0, 255));
          strip.at<float>(i, j) = v;
          grey = grey && v >= 0.0f && v <= 255.0f;
        }
      }
    } else {
      strip = in.image(strip_type, strip_size);
      if (strip_type == CV_32FC1 && !strip.empty()) {
        // Value by value: cv::checkRange compares a float's bits, so it refuses −0.0, a grey level.
        for (int i = 0; i < strip.rows; ++i) {
          for (int j = 0; j < strip.cols; ++j) {
            const float v = strip.at<float>(i, j);
            grey = grey && v >= 0.0f && v <= 255.0f;
          }
        }
      }
    }
    const bool good_strip = !strip.empty() && strip.type() == CV_32FC1 && strip.size() == cv::Size(p.bins, p.rings) && grey;
    const bool first = in.boolean();
    std::optional<topo::CompassReading> r;
    const bool ok_r = fz::attempt([&] { r = first ? compass->rotation(strip, reference) : compass->rotation(reference, strip); },
                                  {"PanoramicCompass::rotation"});
    fz::require(ok_r == good_strip, "rotation() throws exactly on a strip that is not CV_32FC1 rings x bins of grey levels");
    if (ok_r) check_reading(r, p);
    // Angles without reading the input, so that the inputs of earlier findings decode as before.
    const double angle = t == 1 ? std::nan("") : (t == 0 ? 0.3 : -2.0);
    std::optional<topo::DisplacementReading> d;
    const bool ok_d = fz::attempt([&] { d = first ? compass->displacement(strip, reference, angle) : compass->displacement(reference, strip, angle); },
                                  {"PanoramicCompass::displacement"});
    fz::require(ok_d == (good_strip && std::isfinite(angle)),
                "displacement() throws exactly on a strip rotation() refuses or a non-finite angle");
    if (ok_d) check_displacement(d, p);
  }

  // displacement() under fuzzed sectors, bands and max_sector_shift (some invalid), with fuzzed
  // angles (read last, so that the inputs of earlier findings decode as before).
  topo::PanoramicCompass::Params q = p;
  if (in.boolean()) {
    q.sectors = in.integer(6, 32);
    q.bands = in.integer(1, 10);
    q.max_sector_shift = in.finite(1e-3, kPi / 4);
  } else {
    q.sectors = in.count_int(0, 40);
    q.bands = in.count_int(0, 12);
    q.max_sector_shift = in.number(0.0, 1.0);
  }
  std::optional<topo::PanoramicCompass> other;
  if (!fz::attempt([&] { other.emplace(q); }, {"PanoramicCompass::Params::validate"})) return 0;
  check_displacement(other->displacement(reference, reference, 0.0), q);
  const double angle = in.chance(16) ? (in.boolean() ? std::nan("") : std::numeric_limits<double>::infinity()) : in.finite(-1e6, 1e6);
  std::optional<topo::DisplacementReading> d;
  const bool ok_d = fz::attempt([&] { d = other->displacement(second_live, reference, angle); }, {"PanoramicCompass::displacement"});
  fz::require(ok_d == std::isfinite(angle), "displacement() throws exactly on a non-finite angle (the strips are unwrap()'s)");
  if (ok_d) check_displacement(d, q);
  return 0;
}
