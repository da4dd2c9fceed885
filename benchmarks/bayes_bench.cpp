// bayes: the two per-frame kernels of 002's saliency net.
//
// BM_NaiveBayesSelect/10blobs_5features — eq. (6)-(7) over a saliency set of 10 blobs with 5
// features of 3 levels (random CPTs, fixed seed). OpenCV has no discrete Bayesian network, so
// the peer is the same posterior as a user would write it with cv::Mat CPTs: per blob and class,
// the product over features of Σ_b P(B_i = b | o) P(O_i | B_i = b), normalised, then the argmax
// and the margin. The floor is a memcpy of the 10 × 5 observation levels.
//
// BM_BlobFeatures/320x240 — F1-F3 of Table 1 (moments, centroid, area, box along γ, aspect) of
// one rotated elliptic blob in a 320 × 240 mask. Peer: cv::moments(mask, binaryImage) for
// eq. (5) plus cv::findContours + cv::minAreaRect on the blob's outline for the box; floor: a
// memcpy of the mask.
//
// Both check their output before timing: ours against the peer's answer (same blob index, p_o
// and p_d to 1e-12; same area and centroid to 1e-9, aspect within 5 %).
#include "bench_common.hpp"

#include <sensorimotor/bayes.hpp>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <random>
#include <vector>

namespace sensorimotor::bench {
namespace {

constexpr int kBlobs = 10, kFeatures = 5, kLevels = 3;

// A random distribution over n states, every entry >= 0.05 before normalising.
Eigen::RowVectorXd random_row(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u(0.05, 1.0);
  Eigen::RowVectorXd r(n);
  for (int k = 0; k < n; ++k) r[k] = u(rng);
  return r / r.sum();
}

NaiveBayesNet random_net(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  NaiveBayesNet net(std::vector<int>(kFeatures, kLevels));
  net.set_prior(0.3);
  for (std::size_t i = 0; i < kFeatures; ++i) {
    Eigen::Matrix2d b;
    b.row(0) = random_row(rng, 2);
    b.row(1) = random_row(rng, 2);
    net.set_b_given_object(i, b);
    Eigen::MatrixXd o(2, kLevels);
    o.row(0) = random_row(rng, kLevels);
    o.row(1) = random_row(rng, kLevels);
    net.set_o_given_b(i, o);
  }
  return net;
}

Eigen::MatrixXi random_candidates(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> level(0, kLevels - 1);
  Eigen::MatrixXi c(kBlobs, kFeatures);
  for (int r = 0; r < kBlobs; ++r) {
    for (int i = 0; i < kFeatures; ++i) c(r, i) = level(rng);
  }
  return c;
}

// The peer: the CPTs as cv::Mat (CV_64F, row o / row b), the posterior in linear space.
struct PeerNet {
  double prior = 0.5;
  std::vector<cv::Mat> b_given_object, o_given_b;

  explicit PeerNet(const NaiveBayesNet& net) : prior(net.prior()) {
    for (std::size_t i = 0; i < net.features(); ++i) {
      cv::Mat b(2, 2, CV_64F), o(2, net.levels(i), CV_64F);
      for (int r = 0; r < 2; ++r) {
        for (int c = 0; c < 2; ++c) b.at<double>(r, c) = net.b_given_object(i)(r, c);
        for (int c = 0; c < o.cols; ++c) o.at<double>(r, c) = net.o_given_b(i)(r, c);
      }
      b_given_object.push_back(b);
      o_given_b.push_back(o);
    }
  }

  Selection select(const cv::Mat& candidates) const {  // CV_32S, blobs x features
    Selection best;
    double second = -1.0, top = -1.0;
    for (int r = 0; r < candidates.rows; ++r) {
      double joint[2] = {1.0 - prior, prior};
      for (int o = 0; o < 2; ++o) {
        for (int i = 0; i < candidates.cols; ++i) {
          const int k = candidates.at<int>(r, i);
          const cv::Mat& b = b_given_object[static_cast<std::size_t>(i)];
          const cv::Mat& l = o_given_b[static_cast<std::size_t>(i)];
          joint[o] *= b.at<double>(o, 0) * l.at<double>(0, k) + b.at<double>(o, 1) * l.at<double>(1, k);
        }
      }
      const double p = joint[1] / (joint[0] + joint[1]);
      if (p > top) {
        second = top;
        top = p;
        best.index = static_cast<std::size_t>(r);
      } else {
        second = std::max(second, p);
      }
    }
    best.p_o = top;
    best.p_d = second < 0.0 ? top : top - second;
    return best;
  }
};

cv::Mat to_mat(const Eigen::MatrixXi& c) {
  cv::Mat m(static_cast<int>(c.rows()), static_cast<int>(c.cols()), CV_32S);
  for (int r = 0; r < m.rows; ++r) {
    for (int i = 0; i < m.cols; ++i) m.at<int>(r, i) = c(r, i);
  }
  return m;
}

// A filled ellipse of semi-axes 60 x 25 px at 30°, centred off the image centre.
cv::Mat ellipse_mask(cv::Size size) {
  cv::Mat mask(size, CV_8UC1, cv::Scalar(0));
  cv::ellipse(mask, cv::Point(size.width / 2 + 17, size.height / 2 - 9), cv::Size(60, 25), 30.0, 0.0, 360.0, cv::Scalar(255),
              cv::FILLED, cv::LINE_8);
  return mask;
}

struct PeerFeatures {
  cv::Moments moments;
  cv::RotatedRect box;
};

PeerFeatures peer_features(const cv::Mat& mask, std::vector<std::vector<cv::Point>>& contours) {
  PeerFeatures f;
  f.moments = cv::moments(mask, true);
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  std::size_t largest = 0;
  for (std::size_t i = 1; i < contours.size(); ++i) {
    if (contours[i].size() > contours[largest].size()) largest = i;
  }
  if (!contours.empty()) f.box = cv::minAreaRect(contours[largest]);
  return f;
}

const bool registered = [] {
  const std::string select_size = "10blobs_5features";
  add("BM_NaiveBayesSelect/" + select_size, [](benchmark::State& state) {
    const NaiveBayesNet net = random_net(7);
    const PeerNet peer(net);
    std::vector<Eigen::MatrixXi> sets;
    for (std::uint64_t s = 0; s < 16; ++s) sets.push_back(random_candidates(100 + s));
    for (const Eigen::MatrixXi& c : sets) {
      const std::optional<Selection> ours = net.select(c);
      const Selection theirs = peer.select(to_mat(c));
      if (!check(state, ours && ours->index == theirs.index && std::abs(ours->p_o - theirs.p_o) < 1e-12 &&
                            std::abs(ours->p_d - theirs.p_d) < 1e-12,
                 "NaiveBayesNet::select disagrees with the linear-space evaluation")) {
        return;
      }
    }
    std::size_t n = 0;
    for (auto _ : state) {
      std::optional<Selection> s = net.select(sets[n++ & 15]);
      benchmark::DoNotOptimize(s);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kBlobs);
  });
  // Peer: the same eq. (6)-(7) in linear space over cv::Mat CPTs; OpenCV has no discrete Bayesian network.
  add("BM_NaiveBayesSelect_Peer/" + select_size, [](benchmark::State& state) {
    const PeerNet peer(random_net(7));
    std::vector<cv::Mat> sets;
    for (std::uint64_t s = 0; s < 16; ++s) sets.push_back(to_mat(random_candidates(100 + s)));
    const Selection first = peer.select(sets[0]);
    if (!check(state, first.p_o >= 0.0 && first.p_o <= 1.0 && first.p_d >= 0.0, "peer posterior outside [0, 1]")) return;
    std::size_t n = 0;
    for (auto _ : state) {
      Selection s = peer.select(sets[n++ & 15]);
      benchmark::DoNotOptimize(s);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kBlobs);
  });
  add("BM_NaiveBayesSelect_Floor/" + select_size,
      [](benchmark::State& state) { memcpy_floor(state, kBlobs * kFeatures * sizeof(int)); });

  const ImageSize qvga = image_sizes()[0];
  add(std::string("BM_BlobFeatures/") + qvga.name, [qvga](benchmark::State& state) {
    const cv::Mat mask = ellipse_mask(qvga.size);
    std::vector<std::vector<cv::Point>> contours;
    const PeerFeatures theirs = peer_features(mask, contours);
    const BlobFeatures ours = blob_features(mask);
    const double peer_aspect = std::min(theirs.box.size.width, theirs.box.size.height) /
                               std::max(theirs.box.size.width, theirs.box.size.height);
    if (!check(state,
               std::abs(ours.area - theirs.moments.m00) < 1e-9 &&
                   std::abs(ours.centroid.x - theirs.moments.m10 / theirs.moments.m00) < 1e-9 &&
                   std::abs(ours.centroid.y - theirs.moments.m01 / theirs.moments.m00) < 1e-9 &&
                   std::abs(ours.aspect - peer_aspect) < 0.05 * peer_aspect,
               "blob_features disagrees with cv::moments / cv::minAreaRect")) {
      return;
    }
    for (auto _ : state) {
      BlobFeatures f = blob_features(mask);
      benchmark::DoNotOptimize(f);
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(mask.total()));
  });
  // Peer: cv::moments + findContours + minAreaRect, OpenCV's own moments and oriented box of a blob.
  add(std::string("BM_BlobFeatures_Peer/") + qvga.name, [qvga](benchmark::State& state) {
    const cv::Mat mask = ellipse_mask(qvga.size);
    std::vector<std::vector<cv::Point>> contours;
    const PeerFeatures first = peer_features(mask, contours);
    if (!check(state, first.moments.m00 > 0.0 && contours.size() == 1, "peer found no single blob")) return;
    for (auto _ : state) {
      PeerFeatures f = peer_features(mask, contours);
      benchmark::DoNotOptimize(f);
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(mask.total()));
  });
  add(std::string("BM_BlobFeatures_Floor/") + qvga.name,
      [qvga](benchmark::State& state) { memcpy_floor(state, static_cast<std::size_t>(qvga.size.area())); });
  return true;
}();

}  // namespace
}  // namespace sensorimotor::bench
