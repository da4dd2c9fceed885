// Fuzz target: sensorimotor::vocabulary::MotorVocabulary::learn / learn_auto, classify, nearest,
// dual (vocabulary/motor_vocabulary.hpp) and kmeans2 on fuzzed samples, k, seeds and Params.
//
// Contract: InvalidArgument, or a vocabulary of k words (learn) or of k in [auto_k_min,
// auto_k_max] (learn_auto) with finite centroids, unique valid labels, supports plus outliers
// equal to the sample count, a finite outlier distance >= 0; classify() of every sample is
// nothing or the nearest word within that distance; nearest() is the brute-force nearest
// normalised centroid; dual() is nothing or a word id; kmeans2's labels are nearest centroids
// and its compactness their sum.

#include "fuzz_support.hpp"

#include <sensorimotor/vocabulary.hpp>

#include <cmath>
#include <cstdint>
#include <optional>
#include <set>
#include <string>

namespace fz = sensorimotor::fuzz;
namespace voc = sensorimotor::vocabulary;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  const bool automatic = in.chance(40);
  const Eigen::Index n = in.size_like(static_cast<Eigen::Index>(in.integer(1, 200)), 3);
  const Eigen::Index cols = in.size_like(2, 3);
  Eigen::MatrixXd samples = in.chance(200) ? in.matrix(n, cols, -5.0, 5.0) : Eigen::MatrixXd(in.matrix(n, cols, -1.0, 1.0) * in.finite(1e-6, 10.0));
  const int k = in.count_int(1, 12);
  const std::uint64_t seed = in.bits(8);
  // Work bounded (O(attempts · iterations · N k)); the limits themselves are probed with
  // out-of-range values.
  const int attempts = in.chance(16) ? in.pick({-1, 0, 1001}) : in.integer(1, 4);
  voc::MotorVocabulary::Params p;
  if (in.chance(60)) {
    p.max_iterations = in.chance(16) ? in.pick({-1, 0, 1000001}) : in.integer(1, 100);
    p.outlier_sigmas = in.number(0.1, 10.0);
    p.zero_fraction = in.number(0.0, 0.9);
    p.auto_k_min = in.count_int(2, 4);
    p.auto_k_max = in.count_int(2, 8);
    p.silhouette_samples = in.count_size(2, 100);
  }

  std::optional<voc::MotorVocabulary> v;
  const bool ok = fz::attempt(
      [&] {
        if (automatic) {
          v.emplace(voc::MotorVocabulary::learn_auto(samples, seed, attempts, p));
        } else {
          v.emplace(voc::MotorVocabulary::learn(samples, k, seed, attempts, p));
        }
      },
      {"MotorVocabulary::learn", "MotorVocabulary::learn_auto", "MotorVocabulary::Params::validate"});
  if (!ok) return 0;

  fz::require(samples.cols() == 2 && samples.rows() >= 1 && fz::all_finite(samples), "learn accepted only finite N x 2 samples");
  if (!automatic) fz::require(v->size() == k, "learn gives k words");
  if (automatic) fz::require(v->size() >= p.auto_k_min && v->size() <= std::max<int>(p.auto_k_min, p.auto_k_max), "learn_auto's k lies in the range");
  fz::require(std::isfinite(v->outlier_distance()) && v->outlier_distance() >= 0.0, "the outlier distance is finite and >= 0");
  std::set<std::string> labels;
  std::size_t support = v->training_outliers();
  for (const voc::MotorWord& w : v->words()) {
    fz::require(fz::all_finite(w.centroid), "a centroid is finite");
    fz::require(!w.label.empty() && labels.insert(w.label).second, "labels are non-empty and unique");
    support += w.support;
  }
  fz::require(support == static_cast<std::size_t>(samples.rows()), "supports plus outliers count every sample");
  for (Eigen::Index i = 0; i < samples.rows(); ++i) {
    const Eigen::Vector2d s = samples.row(i).transpose();
    const voc::MotorVocabulary::Nearest nearest = v->nearest(s);
    double best = INFINITY;
    int best_w = 0;
    for (int w = 0; w < v->size(); ++w) {
      const double d = (v->normalise(v->word(w).centroid) - v->normalise(s)).norm();
      if (d < best) {
        best = d;
        best_w = w;
      }
    }
    fz::require(fz::near(nearest.distance, best, 1e-9), "nearest() is the brute-force nearest distance",
                fz::text(nearest.distance) + " vs " + fz::text(best));
    fz::require(nearest.word == best_w || fz::near((v->normalise(v->word(nearest.word).centroid) - v->normalise(s)).norm(), best, 1e-9),
                "nearest() is a nearest word");
    const std::optional<int> c = v->classify(s);
    fz::require(c.has_value() == (nearest.distance <= v->outlier_distance()), "classify() is nothing exactly for outliers");
    if (c) fz::require(*c == nearest.word, "classify() is the nearest word");
  }
  for (int w = 0; w < v->size(); ++w) {
    const std::optional<int> d = v->dual(w);
    fz::require(!d || (*d >= 0 && *d < v->size()), "dual() is nothing or a word id");
  }

  // kmeans2 on the same samples, checked against a brute-force assignment.
  if (!automatic && samples.rows() <= 60) {
    const voc::Points2 z = samples;
    voc::KMeansResult r;
    if (!fz::attempt([&] { r = voc::kmeans2(z, k, seed, attempts, p.max_iterations); }, {"vocabulary::kmeans2"})) {
      fz::fail("kmeans2 rejected samples learn accepted");
    }
    double total = 0.0;
    for (Eigen::Index i = 0; i < z.rows(); ++i) {
      const int l = r.labels[static_cast<std::size_t>(i)];
      fz::require(l >= 0 && l < k, "a label is a cluster index");
      const double d = (z.row(i) - r.centroids.row(l)).squaredNorm();
      for (int j = 0; j < k; ++j) {
        fz::require(d <= (z.row(i) - r.centroids.row(j)).squaredNorm() * (1 + 1e-12) + 1e-300, "a label is the nearest centroid");
      }
      total += d;
    }
    fz::require(fz::near(total, r.compactness, 1e-9), "compactness is the sum of squared distances");
  }
  return 0;
}
