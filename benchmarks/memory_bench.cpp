// memory: nearest-record search of VisuomotorMemory over N records of iCub-sized postures
// (head 6, arm 7 joints) — body attraction (eq. 15-17, head postures only) and the
// anticipation search (eq. 19-20, [q_h, q_a]) — against cv::batchDistance (K = 1, L2²) over
// the same postures in a CV_32F N x d matrix (batchDistance takes no CV_64F), and a memcpy
// of the posture bytes the search must read as the floor.
#include "bench_common.hpp"

#include <sensorimotor/memory.hpp>

#include <opencv2/core.hpp>

#include <limits>
#include <random>
#include <vector>

namespace sensorimotor::bench {
namespace {

constexpr Eigen::Index kHead = 6, kArm = 7;
constexpr int kQueries = 64;

struct Fixture {
  VisuomotorMemory memory;
  cv::Mat heads32, postures32;  // N x 6 and N x 13, CV_32F, row = record (oldest first)
  std::vector<Eigen::VectorXd> head_queries, arm_queries;

  explicit Fixture(std::size_t n) : memory(VisuomotorMemory::Params{n, kHead, kArm}) {
    std::mt19937_64 rng(n);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    VisuomotorRecord r;
    r.body_image = cv::Mat(8, 8, CV_8UC3, cv::Scalar::all(100));
    r.body_mask = cv::Mat(8, 8, CV_8UC1, cv::Scalar(255));
    r.crop_offset = {-4, -4};
    r.head_posture.resize(kHead);
    r.arm_posture.resize(kArm);
    heads32.create(static_cast<int>(n), kHead, CV_32F);
    postures32.create(static_cast<int>(n), kHead + kArm, CV_32F);
    for (std::size_t i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j < kHead; ++j) r.head_posture[j] = unit(rng);
      for (Eigen::Index j = 0; j < kArm; ++j) r.arm_posture[j] = unit(rng);
      r.salient_point = {160 + 100 * unit(rng), 120 + 100 * unit(rng)};
      r.time_s = static_cast<double>(i);
      r.correlation = 0.9;
      memory.add(r);
      for (Eigen::Index j = 0; j < kHead; ++j) {
        heads32.at<float>(static_cast<int>(i), static_cast<int>(j)) = static_cast<float>(r.head_posture[j]);
        postures32.at<float>(static_cast<int>(i), static_cast<int>(j)) = static_cast<float>(r.head_posture[j]);
      }
      for (Eigen::Index j = 0; j < kArm; ++j) {
        postures32.at<float>(static_cast<int>(i), static_cast<int>(kHead + j)) = static_cast<float>(r.arm_posture[j]);
      }
    }
    for (int q = 0; q < kQueries; ++q) {
      Eigen::VectorXd h(kHead), a(kArm);
      for (Eigen::Index j = 0; j < kHead; ++j) h[j] = unit(rng);
      for (Eigen::Index j = 0; j < kArm; ++j) a[j] = unit(rng);
      head_queries.push_back(h);
      arm_queries.push_back(a);
    }
  }

  // Brute force over record(i), in doubles.
  std::size_t brute(const Eigen::VectorXd& h, const Eigen::VectorXd* a) const {
    std::size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < memory.size(); ++i) {
      double d = (memory.record(i).head_posture - h).squaredNorm();
      if (a != nullptr) d += (memory.record(i).arm_posture - *a).squaredNorm();
      if (d <= best_d) best_d = d, best = i;
    }
    return best;
  }
};

cv::Mat row_of(const Eigen::VectorXd& h, const Eigen::VectorXd* a) {
  cv::Mat q(1, static_cast<int>(h.size() + (a ? a->size() : 0)), CV_32F);
  for (Eigen::Index j = 0; j < h.size(); ++j) q.at<float>(0, static_cast<int>(j)) = static_cast<float>(h[j]);
  if (a != nullptr) {
    for (Eigen::Index j = 0; j < a->size(); ++j) q.at<float>(0, static_cast<int>(h.size() + j)) = static_cast<float>((*a)[j]);
  }
  return q;
}

const bool registered = [] {
  for (const std::size_t n : {std::size_t{100}, std::size_t{1000}, std::size_t{10000}}) {
    const std::string size = std::to_string(n);

    add("BM_MemoryRecall/" + size, [n](benchmark::State& state) {
      const Fixture f(n);
      for (int q = 0; q < 8; ++q) {
        const std::optional<Eigen::VectorXd> arm = f.memory.recall_arm(f.head_queries[q]);
        const std::size_t k = f.brute(f.head_queries[q], nullptr);
        if (!check(state, arm && *arm == f.memory.record(k).arm_posture, "recall_arm differs from brute force")) return;
      }
      int q = 0;
      for (auto _ : state) {
        std::optional<Eigen::VectorXd> arm = f.memory.recall_arm(f.head_queries[q]);
        benchmark::DoNotOptimize(arm);
        q = (q + 1) & (kQueries - 1);
      }
      state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * static_cast<std::int64_t>(n)));
    });
    // Peer: cv::batchDistance (K = 1, L2 squared) over the head postures, OpenCV's nearest-neighbour scan.
    add("BM_MemoryRecall_Peer/" + size, [n](benchmark::State& state) {
      const Fixture f(n);
      std::vector<cv::Mat> queries;
      for (const auto& h : f.head_queries) queries.push_back(row_of(h, nullptr));
      cv::Mat dist, nidx;
      for (int q = 0; q < 8; ++q) {
        cv::batchDistance(queries[q], f.heads32, dist, CV_32F, nidx, cv::NORM_L2SQR, 1);
        if (!check(state, static_cast<std::size_t>(nidx.at<int>(0, 0)) == f.brute(f.head_queries[q], nullptr),
                   "batchDistance found another nearest record")) {
          return;
        }
      }
      int q = 0;
      for (auto _ : state) {
        cv::batchDistance(queries[q], f.heads32, dist, CV_32F, nidx, cv::NORM_L2SQR, 1);
        Eigen::VectorXd arm = f.memory.record(static_cast<std::size_t>(nidx.at<int>(0, 0))).arm_posture;
        benchmark::DoNotOptimize(arm.data());
        q = (q + 1) & (kQueries - 1);
      }
      state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * static_cast<std::int64_t>(n)));
    });
    add("BM_MemoryRecall_Floor/" + size,
        [n](benchmark::State& state) { memcpy_floor(state, n * static_cast<std::size_t>(kHead) * sizeof(double)); });

    add("BM_MemoryNearestPosture/" + size, [n](benchmark::State& state) {
      const Fixture f(n);
      for (int q = 0; q < 8; ++q) {
        const auto k = f.memory.nearest_posture(f.head_queries[q], f.arm_queries[q]);
        if (!check(state, k && *k == f.brute(f.head_queries[q], &f.arm_queries[q]), "nearest_posture differs from brute force")) return;
      }
      int q = 0;
      for (auto _ : state) {
        std::optional<std::size_t> k = f.memory.nearest_posture(f.head_queries[q], f.arm_queries[q]);
        benchmark::DoNotOptimize(k);
        q = (q + 1) & (kQueries - 1);
      }
      state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * static_cast<std::int64_t>(n)));
    });
    // Peer: cv::batchDistance (K = 1, L2 squared) over [q_h, q_a], OpenCV's nearest-neighbour scan.
    add("BM_MemoryNearestPosture_Peer/" + size, [n](benchmark::State& state) {
      const Fixture f(n);
      std::vector<cv::Mat> queries;
      for (int q = 0; q < kQueries; ++q) queries.push_back(row_of(f.head_queries[q], &f.arm_queries[q]));
      cv::Mat dist, nidx;
      for (int q = 0; q < 8; ++q) {
        cv::batchDistance(queries[q], f.postures32, dist, CV_32F, nidx, cv::NORM_L2SQR, 1);
        if (!check(state, static_cast<std::size_t>(nidx.at<int>(0, 0)) == f.brute(f.head_queries[q], &f.arm_queries[q]),
                   "batchDistance found another nearest record")) {
          return;
        }
      }
      int q = 0;
      for (auto _ : state) {
        cv::batchDistance(queries[q], f.postures32, dist, CV_32F, nidx, cv::NORM_L2SQR, 1);
        benchmark::DoNotOptimize(nidx.data);
        q = (q + 1) & (kQueries - 1);
      }
      state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * static_cast<std::int64_t>(n)));
    });
    add("BM_MemoryNearestPosture_Floor/" + size, [n](benchmark::State& state) {
      memcpy_floor(state, n * static_cast<std::size_t>(kHead + kArm) * sizeof(double));
    });
  }
  return true;
}();

}  // namespace
}  // namespace sensorimotor::bench
