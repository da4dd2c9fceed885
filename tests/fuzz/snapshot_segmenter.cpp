// Fuzz target: sensorimotor::SnapshotSegmenter (segmentation/snapshot_segmenter.hpp):
// construction and segment() (both overloads), responsibilities().
//
// A background model learned from a few fuzzed frames of a small size (with or without
// disparity), a hand mixture of fuzzed components, fuzzed Params (weights, outlier density,
// border, extents, iterations, tolerance, window size, weight estimation, tracking, outline
// test, lighting gain, EM grid subsample), then a
// few frames — fuzzed images of the model's size or another size or type — with fuzzed
// disparity, exclusion masks and priors (NaN, huge, not symmetric, singular). Contract:
// InvalidArgument exactly for what segment() documents; otherwise a result whose probability
// image is CV_32F of the frame's size in [0, 1] and 0 at excluded pixels, ū finite, Σ̄
// symmetric positive definite, weights in (0, 1) summing to 1, at most max_iterations
// iterations, object mass the sum of the probability image, fill in [0, 1], windows of the
// window size, found only with at least min_object_mass; responsibilities that sum to 1 at
// every pixel left in and whose object plane is the probability image; and the caller-owned
// overload gives the same result as the segmenter's own from the same state, and the same
// lighting gain, in [0.5, 2] (1 without track_gain).

#include "fuzz_support.hpp"

#include <sensorimotor/segmentation/background_model.hpp>
#include <sensorimotor/segmentation/color_gmm.hpp>
#include <sensorimotor/segmentation/snapshot_segmenter.hpp>

#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace fz = sensorimotor::fuzz;
using sensorimotor::BackgroundModel;
using sensorimotor::ColorGmm;
using sensorimotor::MixtureWeights;
using sensorimotor::ObjectPrior;
using sensorimotor::Segmentation;
using sensorimotor::SnapshotSegmenter;

namespace {

cv::Mat disparity_image(fz::Input& in, cv::Size size) {
  cv::Mat d(size, CV_32FC1);
  const double base = in.uniform(1.0, 60.0);
  for (int y = 0; y < d.rows; ++y) {
    for (int x = 0; x < d.cols; ++x) {
      d.at<float>(y, x) = in.chance(30) ? in.number_f(-5.0f, 100.0f) : static_cast<float>(base + 0.2 * ((x * 3 + y) % 7));
    }
  }
  return d;
}

bool params_valid(const SnapshotSegmenter::Params& p) {
  const MixtureWeights& w = p.initial_weights;
  const auto open01 = [](double v) { return v > 0.0 && v < 1.0; };
  const auto in = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
  return open01(w.background) && open01(w.hand) && open01(w.object) && open01(w.outlier) &&
         std::abs(w.background + w.hand + w.object + w.outlier - 1.0) <= 1e-6 && in(p.outlier_density, 1e-6, 1e6) &&
         p.hand_border >= 0.0 && p.hand_border < 1.0 && in(p.hand_border_sigma, 0.5, 100.0) && in(p.initial_extent, 0.01, 10.0) &&
         in(p.track_inflation, 1.0, 10.0) && p.max_iterations >= 1 && p.max_iterations <= 1000 && in(p.tolerance, 1e-6, 100.0) &&
         in(p.min_object_mass, 0.0, 1e9) && in(p.min_extent, 0.1, 1e4) && in(p.ellipse_scale, 0.1, 10.0) &&
         p.window_size.width >= 8 && p.window_size.height >= 8 && p.window_size.width <= 1024 && p.window_size.height <= 1024 &&
         p.outline_radius >= 2 && p.outline_radius <= 16 && in(p.outline_tolerance, 0.0, 1.0) && p.em_subsample >= 1 &&
         p.em_subsample <= 4;
}

bool prior_valid(const ObjectPrior& p) {
  if (!fz::all_finite(p.mean) || !fz::all_finite(p.covariance) || fz::max_abs(p.mean) > 1e6) return false;
  const Eigen::Matrix2d& S = p.covariance;
  if (!(std::abs(S(0, 1) - S(1, 0)) <= 1e-9 * (std::abs(S(0, 0)) + std::abs(S(1, 1))))) return false;
  const double ht = 0.5 * (S(0, 0) + S(1, 1)), r = std::hypot(0.5 * (S(0, 0) - S(1, 1)), S(0, 1));
  // Away from the bounds only: the library's eigenvalues and these may differ in the last bits.
  return ht - r >= 1e-6 * (1.0 + 1e-9) && ht + r <= 1e12 * (1.0 - 1e-9);
}

bool prior_near_bounds(const ObjectPrior& p) {
  const Eigen::Matrix2d& S = p.covariance;
  const double ht = 0.5 * (S(0, 0) + S(1, 1)), r = std::hypot(0.5 * (S(0, 0) - S(1, 1)), S(0, 1));
  const auto near = [](double v, double b) { return std::abs(v - b) <= 1e-6 * b; };
  return near(ht - r, 1e-6) || near(ht + r, 1e12) ||
         std::abs(std::abs(S(0, 1) - S(1, 0)) - 1e-9 * (std::abs(S(0, 0)) + std::abs(S(1, 1)))) <= 1e-20;
}

void check_result(const SnapshotSegmenter& seg, const Segmentation& r, const cv::Mat& excluded) {
  const SnapshotSegmenter::Params& p = seg.params();
  const cv::Size size = seg.size();
  fz::require(r.probability.type() == CV_32FC1 && r.probability.size() == size, "probability is CV_32F of the frame's size");
  double mass = 0.0;
  long long used = 0;
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const float v = r.probability.at<float>(y, x);
      fz::require(v >= 0.0f && v <= 1.0f, "P(Θ_o | I_u, u) is in [0, 1]", fz::text(v));
      const bool out = !excluded.empty() && excluded.at<std::uint8_t>(y, x) != 0;
      if (out) fz::require(v == 0.0f, "an excluded pixel has object probability 0");
      used += out ? 0 : 1;
      mass += v;
    }
  }
  fz::require(r.pixels == used, "pixels counts the pixels left in");
  fz::require(fz::near(r.object_mass, mass, 1e-3), "object_mass is the sum of the probability image",
              fz::text(r.object_mass) + " vs " + fz::text(mass));
  fz::require(fz::all_finite(r.mean) && fz::all_finite(r.covariance), "ū and Σ̄ are finite");
  const Eigen::Matrix2d& S = r.covariance;
  fz::require(std::abs(S(0, 1) - S(1, 0)) <= 1e-9 * (1.0 + S.cwiseAbs().maxCoeff()), "Σ̄ is symmetric");
  fz::require(S(0, 0) > 0.0 && S.determinant() > 0.0, "Σ̄ is positive definite");
  const MixtureWeights& w = r.weights;
  for (const double v : {w.background, w.hand, w.object, w.outlier}) fz::require(v > 0.0 && v < 1.0, "a weight is in (0, 1)");
  fz::require(std::abs(w.background + w.hand + w.object + w.outlier - 1.0) <= 1e-6, "the weights sum to 1");
  fz::require(r.iterations >= 0 && r.iterations <= p.max_iterations, "at most max_iterations EM iterations");
  fz::require(!r.found || r.object_mass >= p.min_object_mass, "found only with min_object_mass");
  fz::require(r.fill >= 0.0 && r.fill <= 1.0 + 1e-6, "fill is in [0, 1]");
  fz::require(r.window.type() == CV_8UC3 && r.window.size() == p.window_size, "the window is CV_8UC3 of window_size");
  fz::require(r.window_probability.type() == CV_32FC1 && r.window_probability.size() == p.window_size,
              "the window probability is CV_32F of window_size");
  fz::require(std::isfinite(r.ellipse.center.x) && std::isfinite(r.ellipse.center.y) && std::isfinite(r.ellipse.size.width) &&
                  std::isfinite(r.ellipse.size.height) && r.ellipse.size.width >= r.ellipse.size.height - 1e-3f &&
                  r.ellipse.angle > -90.0f - 1e-3f && r.ellipse.angle <= 90.0f + 1e-3f,
              "the ellipse is finite, major axis first, angle in (-90, 90]");
  if (p.record_likelihood) {
    fz::require(r.negative_log_likelihood.size() == static_cast<std::size_t>(r.iterations) + (r.pixels > 0 ? 1 : 0) ||
                    !r.found,
                "the likelihood is recorded once per E-step");
    for (const double l : r.negative_log_likelihood) fz::require(std::isfinite(l), "a recorded L is finite");
  }
  if (r.pixels == 0) return;
  cv::Mat resp;
  fz::require(fz::attempt([&] { seg.responsibilities(r, resp); }), "responsibilities() at a result");
  fz::require(resp.type() == CV_32FC4 && resp.size() == size, "responsibilities are CV_32FC4 of the frame's size");
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const cv::Vec4f v = resp.at<cv::Vec4f>(y, x);
      const bool out = !excluded.empty() && excluded.at<std::uint8_t>(y, x) != 0;
      const double total = static_cast<double>(v[0]) + v[1] + v[2] + v[3];
      fz::require(out ? total == 0.0 : std::abs(total - 1.0) <= 1e-5, "responsibilities sum to 1 (0 where excluded)", fz::text(total));
      const float prob = r.probability.at<float>(y, x);
      fz::require(std::abs(v[2] - prob) <= 2e-3f || (p.refine_outline && prob == 0.0f && v[2] > 0.5f - 2e-3f),
                  "the object responsibility is the probability image (or 0 where the outline test refuted a labelled pixel)",
                  fz::text(v[2]) + " vs " + fz::text(prob));
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  const cv::Size s(in.integer(2, 28), in.integer(2, 20));
  const bool with_disparity = in.boolean();
  BackgroundModel::Params bp;
  bp.smoothing_sigma = in.uniform(0.0, 2.0);
  bp.variance_floor = in.uniform(1.0, 30.0);
  BackgroundModel background(bp);
  const int frames = in.integer(2, 4);
  for (int k = 0; k < frames; ++k) {
    const cv::Mat f = in.image(CV_8UC3, s);
    background.add(f, with_disparity ? disparity_image(in, s) : cv::Mat());
  }
  background.freeze();

  std::vector<ColorGmm::Component> comps(static_cast<std::size_t>(in.integer(1, 3)));
  for (ColorGmm::Component& c : comps) {
    c.weight = 1.0 / static_cast<double>(comps.size());
    c.mean = Eigen::Vector3d(in.uniform(0, 255), in.uniform(0, 255), in.uniform(0, 255));
    const double a = in.uniform(1.0, 400.0), b = in.uniform(1.0, 400.0), e = in.uniform(1.0, 400.0);
    const double off = in.uniform(-0.4, 0.4) * std::sqrt(a * b);
    c.covariance << a, off, 0, off, b, 0, 0, 0, e;
  }
  const ColorGmm hand(comps);

  SnapshotSegmenter::Params p;
  if (in.chance(160)) {
    p.initial_weights.background = in.number(0.0, 1.0);
    p.initial_weights.hand = in.number(0.0, 1.0);
    p.initial_weights.object = in.number(0.0, 1.0);
    if (in.boolean()) {  // usually a valid mixture
      const double w = p.initial_weights.background + p.initial_weights.hand + p.initial_weights.object;
      if (std::isfinite(w) && w > 0.0 && w < 1e300) {
        const double t = in.uniform(0.01, 0.5);
        p.initial_weights.background *= (1 - t) / w;
        p.initial_weights.hand *= (1 - t) / w;
        p.initial_weights.object *= (1 - t) / w;
        p.initial_weights.outlier = t;
      }
    } else {
      p.initial_weights.outlier = in.number(0.0, 1.0);
    }
    p.estimate_weights = in.boolean();
    p.outlier_density = in.number(1e-3, 10.0);
    p.hand_border = in.number(0.0, 0.9);
    p.hand_border_sigma = in.number(0.5, 20.0);
    p.initial_extent = in.number(0.01, 2.0);
    p.track = in.boolean();
    p.track_inflation = in.number(1.0, 3.0);
    p.max_iterations = in.count_int(1, 40);
    p.tolerance = in.number(1e-6, 1.0);
    p.min_object_mass = in.number(0.0, 50.0);
    p.min_extent = in.number(0.1, 10.0);
    p.ellipse_scale = in.number(0.1, 4.0);
    p.window_size = cv::Size(in.count_int(8, 40), in.count_int(8, 40));
    p.record_likelihood = in.boolean();
    p.refine_outline = in.boolean();
    p.outline_radius = in.count_int(2, 16);
    p.outline_tolerance = in.number(0.0, 1.0);
    p.track_gain = in.boolean();
    p.em_subsample = in.count_int(1, 4);
  }
  const bool valid = params_valid(p);
  if (valid) p.max_iterations = std::min(p.max_iterations, 60);
  std::optional<SnapshotSegmenter> seg;
  fz::require(fz::attempt([&] { seg.emplace(background, hand, p); }, {"SnapshotSegmenter"}) == valid,
              "the constructor throws exactly for invalid params");
  if (!valid) return 0;

  const int calls = in.integer(1, 3);
  for (int c = 0; c < calls; ++c) {
    const bool wrong_size = in.chance(12);
    const cv::Size fs = wrong_size ? cv::Size(in.integer(0, 30), in.integer(0, 22)) : s;
    const int type = in.image_type(CV_8UC3);
    const cv::Mat frame = in.image(type, fs);
    const bool give_disparity = in.chance(16) ? !with_disparity : (with_disparity && in.chance(200));
    const cv::Mat disparity = give_disparity ? disparity_image(in, in.chance(12) ? cv::Size(in.integer(1, 30), in.integer(1, 22)) : s)
                                             : cv::Mat();
    cv::Mat excluded;
    if (in.chance(100)) {
      excluded = cv::Mat(in.chance(12) ? cv::Size(in.integer(1, 30), in.integer(1, 22)) : s, in.image_type(CV_8UC1), cv::Scalar::all(0));
      if (excluded.type() == CV_8UC1) {
        const int share = in.byte();
        for (int y = 0; y < excluded.rows; ++y) {
          for (int x = 0; x < excluded.cols; ++x) excluded.at<std::uint8_t>(y, x) = in.byte() < share ? 255 : 0;
        }
      }
    }
    std::optional<ObjectPrior> prior;
    if (in.chance(80)) {
      ObjectPrior pr;
      pr.mean = Eigen::Vector2d(in.number(-10, 40), in.number(-10, 30));
      const double a = in.number(1e-7, 400.0), b = in.number(1e-7, 400.0);
      const double off = in.chance(200) ? in.uniform(-0.9, 0.9) * std::sqrt(std::abs(a * b)) : in.number(-100, 100);
      pr.covariance << a, off, in.chance(16) ? in.number(-100, 100) : off, b;
      prior = pr;
    }
    if (prior && prior_near_bounds(*prior)) prior.reset();
    const bool expected = !frame.empty() && frame.type() == CV_8UC3 && fs == s &&
                          (disparity.empty() || (with_disparity && disparity.size() == s)) &&
                          (excluded.empty() || (excluded.type() == CV_8UC1 && excluded.size() == s)) &&
                          (!prior || prior_valid(*prior));
    // The caller-owned overload from the same state must agree with the segmenter's own.
    SnapshotSegmenter twin = *seg;
    Segmentation own;
    const bool ok = fz::attempt([&] { seg->segment(frame, disparity, excluded, prior); }, {"SnapshotSegmenter::segment"});
    fz::require(ok == expected, "segment() throws exactly for a wrong frame, disparity, mask or prior");
    if (!ok) continue;
    check_result(*seg, seg->result(), excluded);
    fz::require(fz::attempt([&] { twin.segment(frame, disparity, excluded, prior, own); }), "the caller-owned overload");
    const Segmentation& r = seg->result();
    fz::require(own.mean == r.mean && own.covariance == r.covariance && own.iterations == r.iterations &&
                    own.found == r.found && fz::same_pixels(own.probability, r.probability) &&
                    fz::same_pixels(own.window, r.window),
                "segment(…, out) equals segment() from the same state");
    fz::require(seg->gain() >= 0.5 && seg->gain() <= 2.0 && (p.track_gain || seg->gain() == 1.0),
                "the lighting gain is in [0.5, 2] (1 without track_gain)", fz::text(seg->gain()));
    fz::require(twin.gain() == seg->gain(), "both overloads estimate the same gain");
  }
  return 0;
}
