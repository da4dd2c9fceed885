// Fuzz target: servo::TaskSolver (servo/task_solver.hpp) and servo::joint_limit_avoidance
// (servo/joint_limits.hpp).
//
// TaskSolver: fuzzed Params (thresholds, damping bands, any value), then solve() on task
// Jacobians of any shape (0 … 7 rows, 0 … 17 columns), full or low rank, scaled from 1e-8 to
// 1e150, with errors and secondary tasks of any size and value. Contract: construction
// throws exactly on invalid Params; solve throws exactly on a bad shape, size or non-finite
// value; otherwise q̇ is finite and equals J^# e + P z formed from pseudo_inverse() and
// null_space_projector(), P is symmetric and idempotent with J P = 0 up to the dropped
// singular values, the rank counts the σ > τ, σ decreases, and undamped full-row-rank tasks
// are met (J q̇ = e).
// joint_limit_avoidance: positions and limits of any sizes and values, both overloads.
// Contract: throws exactly on sizes that disagree, NaN/Inf, q_min >= q_max or gain outside
// [0, 1e300];
// otherwise q_n is finite, |q_n| <= K tan(1.5), points toward mid-range and equals eq. (9).

#include "fuzz_support.hpp"

#include <sensorimotor/servo/joint_limits.hpp>
#include <sensorimotor/servo/task_solver.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

namespace fz = sensorimotor::fuzz;
namespace sv = sensorimotor::servo;

namespace {

bool solver_params_valid(const sv::TaskSolver::Params& p) {
  const auto ge0 = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!ge0(p.singular_threshold) || !ge0(p.damping_band) || !ge0(p.max_damping)) return false;
  if (p.damping_band > 0.0 && (!(p.damping_band > p.singular_threshold) || !(p.max_damping > 0.0))) return false;
  return true;
}

void fuzz_solver(fz::Input& in) {
  sv::TaskSolver::Params p;
  if (in.boolean()) {
    p.singular_threshold = in.number(0.0, 1e-3);
    p.damping_band = in.chance(128) ? 0.0 : in.number(0.0, 0.5);
    p.max_damping = in.number(0.0, 0.5);
  }
  std::optional<sv::TaskSolver> solver;
  const bool constructed = fz::attempt([&] { solver.emplace(p); }, {"TaskSolver::Params::validate"});
  fz::require(constructed == solver_params_valid(p), "TaskSolver(params) throws exactly on invalid Params");
  if (!constructed) return;
  const bool before = fz::attempt([&] { (void)solver->pseudo_inverse(); });
  fz::require(!before, "pseudo_inverse() throws before the first solve()");

  const int solves = in.integer(1, 3);
  for (int s = 0; s < solves && !in.empty(); ++s) {
    const Eigen::Index m = in.chance(16) ? in.integer(0, 7) : in.integer(1, 6);
    const Eigen::Index n = in.chance(16) ? in.integer(0, 17) : in.integer(1, 16);
    Eigen::MatrixXd J;
    const double scale = in.pick<double>({1.0, 1.0, 1e-8, 1e-3, 1e3, 1e8, 1e150});
    switch (in.integer(0, 2)) {
      case 0: J = scale * in.matrix(m, n, -1.0, 1.0); break;
      case 1: {  // rank r < min(m, n)
        const Eigen::Index r = in.integer(0, static_cast<int>(std::max<Eigen::Index>(0, std::min(m, n) - 1)));
        J = scale * in.finite_vector(m * r, -1.0, 1.0).reshaped(m, r) * in.finite_vector(r * n, -1.0, 1.0).reshaped(r, n);
        break;
      }
      default: J = scale * in.finite_vector(m * n, -1.0, 1.0).reshaped(m, n); break;
    }
    const double e_scale = in.pick<double>({1.0, 1e-6, 1e3, 1e200});
    const Eigen::VectorXd e = e_scale * in.vector(in.size_like(m), -1.0, 1.0);
    const Eigen::Index z_size = in.chance(64) ? 0 : in.size_like(n, 17);
    const Eigen::VectorXd z = in.vector(z_size, -1.0, 1.0);
    const bool valid = m >= 1 && m <= sv::kMaxTaskRows && n >= 1 && n <= sv::kMaxJoints && e.size() == m &&
                       (z.size() == 0 || z.size() == n) && fz::all_finite(J) && fz::all_finite(e) && fz::all_finite(z);
    const sv::JointVector* dq = nullptr;
    std::string message;
    const bool ok = fz::attempt([&] { dq = &solver->solve(J, e, z); }, {"TaskSolver::solve"}, &message);
    if (!ok && valid) {  // documented: a q̇ beyond double's range, only from huge |e| / sigma or |z|
      const double sigma_min = solver->sigma_min();
      const double reach = std::max(fz::max_abs(e) / std::max(std::max(sigma_min, p.singular_threshold), 1e-308), fz::max_abs(z));
      const bool sigma_overflow = message.find("must have finite singular values") != std::string::npos && fz::max_abs(J) > 1e300;
      // (|e| or |z| near DBL_MAX may overflow U^T e or P z on the way to a finite q̇.)
      const bool near_max = fz::max_abs(e) > 1e300 || fz::max_abs(z) > 1e300;
      fz::require((message.find("must give a finite dq") != std::string::npos && (reach > 1e290 || near_max)) || sigma_overflow,
                  "solve rejects valid arguments only when a singular value or dq overflows", message);
      continue;
    }
    fz::require(ok == valid, "solve throws exactly on a bad shape, size or non-finite value");
    if (!ok) continue;
    fz::require(dq->size() == n && fz::all_finite(*dq), "dq is finite with n elements");
    const auto& sigma = solver->singular_values();
    const Eigen::Index k = std::min(m, n);
    fz::require(sigma.size() == k, "min(m, n) singular values");
    Eigen::Index rank = 0;
    for (Eigen::Index i = 0; i < k; ++i) {
      fz::require(std::isfinite(sigma[i]) && sigma[i] >= 0.0 && (i == 0 || sigma[i] <= sigma[i - 1]),
                  "singular values are finite, >= 0 and decreasing");
      rank += sigma[i] > p.singular_threshold && sigma[i] >= std::numeric_limits<double>::min();
    }
    fz::require(solver->rank() == rank, "rank = number of sigma > tau and >= DBL_MIN");
    fz::require(solver->sigma_min() == sigma[k - 1], "sigma_min is the smallest singular value");
    fz::require(std::isfinite(solver->damping()) && solver->damping() >= 0.0 && solver->damping() <= p.max_damping * (1 + 1e-12),
                "damping in [0, lambda_max]");
    const sv::InverseMatrix pinv = solver->pseudo_inverse();
    const sv::JointMatrix P = solver->null_space_projector();
    fz::require(pinv.rows() == n && pinv.cols() == m && P.rows() == n && P.cols() == n, "J# is n x m, P is n x n");
    fz::require(fz::all_finite(pinv) && fz::all_finite(P), "J# and P are finite");
    fz::require((P - P.transpose()).cwiseAbs().maxCoeff() <= 1e-12, "P is symmetric");
    fz::require((P * P - P).cwiseAbs().maxCoeff() <= 1e-9, "P is idempotent");
    const double jmax = J.cwiseAbs().maxCoeff();
    const double dropped = rank < k ? sigma[rank] : 0.0;
    fz::require((J * P).cwiseAbs().maxCoeff() <= 1e-9 * jmax + 2.0 * dropped, "J P = 0 up to the dropped singular values");
    Eigen::VectorXd expected = pinv * e;
    if (z.size() != 0) expected += P * z;
    const double magnitude = (pinv.cwiseAbs() * e.cwiseAbs()).maxCoeff() + (z.size() ? z.cwiseAbs().maxCoeff() : 0.0);
    const double gap = ((*dq) - expected).cwiseAbs().maxCoeff();
    // (A formed J^# of a J beyond 1e150 has denormal entries, and below 1e-250 the products of
    // e or z with U, V and the factors pass through denormals: compare at moderate scales. So
    // does a damped J^# of a σ near the denormal range, σ / (σ² + λ²) ≈ 1e-320, even for |J| ≈ 1:
    // its few significant bits make the formed J^# e differ from the solver's V (f Uᵀ e).)
    double pinv_min = std::numeric_limits<double>::infinity();
    for (Eigen::Index c = 0; c < pinv.cols(); ++c) {
      for (Eigen::Index r = 0; r < pinv.rows(); ++r) {
        if (pinv(r, c) != 0.0) pinv_min = std::min(pinv_min, std::abs(pinv(r, c)));
      }
    }
    // Componentwise (|J^#| |e|) where the formed J^# has no cancellation; otherwise the SVD's
    // normwise bound, ε-sized relative to |J^#| |e|: a J^# whose entries cancel to exactly 0
    // (a rank-1 J = a bᵀ with zeros in a) can meet an e of 1e200 in those columns, and the
    // solver's V (f Uᵀ e) then carries rounding of ε |e| / σ that the formed product lacks.
    const double normwise = 1e-12 * (pinv.stableNorm() * e.stableNorm() + (z.size() ? z.stableNorm() : 0.0));
    fz::require(gap <= 1e-9 * magnitude + 1e-300 || gap <= normwise || jmax > 1e150 || jmax < 1e-150 || magnitude < 1e-250 ||
                    !(magnitude < 1e300) || pinv_min < 1e-290,
                "dq = J# e + P z (eq. 7, 11)",
                "gap " + fz::text(gap) + ", magnitude " + fz::text(magnitude) + ", normwise " + fz::text(normwise) + ", |J| " + std::to_string(jmax) +
                    ", |e| " + std::to_string(fz::max_abs(e)) + ", |z| " + std::to_string(fz::max_abs(z)));
    // An undamped, well-conditioned, full-row-rank task is met exactly.
    const auto moderate = [](double v) { return v == 0.0 || (v > 1e-100 && v < 1e100); };  // no under/overflow of J^# e
    if (p.damping_band == 0.0 && rank == m && m <= n && sigma[k - 1] > 1e-6 * sigma[0] && moderate(jmax) &&
        moderate(fz::max_abs(e)) && moderate(fz::max_abs(z))) {
      // (J P z is 0 only up to rounding of |J| |z|.)
      const double scale_e = fz::max_abs(e) + jmax * ((pinv.cwiseAbs() * e.cwiseAbs()).maxCoeff() + fz::max_abs(z));
      const double residual = (J * expected - e).cwiseAbs().maxCoeff();
      fz::require(residual <= 1e-6 * (1e-300 + scale_e), "J dq = e for a full-row-rank task",
                  "residual " + std::to_string(residual) + ", scale " + std::to_string(scale_e) + ", sigma " +
                      std::to_string(sigma[0]) + " .. " + std::to_string(sigma[k - 1]));
    }
  }
}

void fuzz_joint_limits(fz::Input& in) {
  const Eigen::Index n = in.integer(0, 9);
  const double scale = in.pick<double>({1.0, 3.0, 1e-6, 1e6, 1e300});
  const Eigen::VectorXd q = scale * in.vector(in.size_like(n), -2.0, 2.0);
  Eigen::VectorXd q_min = scale * in.vector(in.size_like(n), -2.0, 0.0);
  Eigen::VectorXd q_max = scale * in.vector(in.size_like(n), 0.0, 2.0);
  if (in.chance(24) && q_min.size() == q_max.size()) std::swap(q_min, q_max);
  const double gain = in.number(0.0, 2.0);
  const Eigen::Index out_size = in.size_like(q.size());
  bool valid = q.size() >= 1 && q_min.size() == q.size() && q_max.size() == q.size() && fz::all_finite(q) &&
               fz::all_finite(q_min) && fz::all_finite(q_max) && std::isfinite(gain) && gain >= 0.0 && gain <= 1e300;
  for (Eigen::Index i = 0; valid && i < q.size(); ++i) valid = q_min[i] < q_max[i];
  Eigen::VectorXd q_n(out_size);
  const bool into = in.boolean();
  const bool ok = into ? fz::attempt([&] { sv::joint_limit_avoidance(q, q_min, q_max, gain, q_n); }, {"joint_limit_avoidance"})
                       : fz::attempt([&] { q_n = sv::joint_limit_avoidance(q, q_min, q_max, gain); }, {"joint_limit_avoidance"});
  fz::require(ok == (valid && (!into || out_size == q.size())),
              "joint_limit_avoidance throws exactly on bad sizes, NaN/Inf, q_min >= q_max or gain outside [0, 1e300]");
  if (!ok) return;
  fz::require(q_n.size() == q.size() && fz::all_finite(q_n), "q_n is finite with n elements");
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    fz::require(std::abs(q_n[i]) <= gain * std::tan(1.5) * (1 + 1e-12), "|q_n| <= K tan(3/2)");
    // eq. (9) in long double (no overflow of the mid-range or the range).
    const long double lo = q_min[i], hi = q_max[i], x = q[i];
    const long double t = std::clamp(3.0L * (x - 0.5L * (hi + lo)) / (hi - lo), -1.5L, 1.5L);
    const long double expected = -static_cast<long double>(gain) * std::tan(t);
    fz::require(std::abs(static_cast<long double>(q_n[i]) - expected) <= 1e-9L * (1.0L + std::abs(expected)),
                "q_n = -K tan(clamp(3 (q - mid) / range, +-3/2)) (eq. 9)");
    if (gain > 0.0 && std::abs(expected) > std::max(1e-6L * gain, 1e-290L)) {  // (not lost to underflow)
      fz::require((q_n[i] > 0.0) == (x < 0.5L * (hi + lo)), "q_n points toward mid-range");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  if (in.boolean()) {
    fuzz_solver(in);
  } else {
    fuzz_joint_limits(in);
  }
  return 0;
}
