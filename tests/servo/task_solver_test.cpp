// TaskSolver: generalised inverse against the closed form Jᵀ(J Jᵀ)⁻¹, the projector's
// algebra, rank drops and the continuity that variable damping buys near a singularity.
#include "servo_test_support.hpp"

#include <sensorimotor/servo/task_solver.hpp>

#include <sensorimotor_test.hpp>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace servo = sensorimotor::servo;
using servo::test::random_matrix;
using servo::test::random_vector;

namespace {

servo::TaskSolver::Params damped(double band, double max_damping) {
  servo::TaskSolver::Params p;
  p.damping_band = band;
  p.max_damping = max_damping;
  return p;
}

// U diag(sigma) Vᵀ with random orthonormal U (m×m) and V (n×n).
Eigen::MatrixXd with_singular_values(std::mt19937_64& rng, Eigen::Index n, const Eigen::VectorXd& sigma) {
  const Eigen::Index m = sigma.size();
  const Eigen::MatrixXd U = random_matrix(rng, m, m).householderQr().householderQ();
  const Eigen::MatrixXd V = random_matrix(rng, n, n).householderQr().householderQ();
  return U * sigma.asDiagonal() * V.leftCols(m).transpose();
}

}  // namespace

TEST(TaskSolver, FullRowRankMatchesTheClosedFormAndProjectsExactly) {
  std::mt19937_64 rng(41);
  for (Eigen::Index m : {1, 3, 5, 6}) {
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::Index n = 7;
      const Eigen::MatrixXd J = random_matrix(rng, m, n);
      const Eigen::VectorXd e = random_vector(rng, m);
      const Eigen::VectorXd z = random_vector(rng, n);
      servo::TaskSolver solver;
      const Eigen::VectorXd dq0 = solver.solve(J, e, Eigen::VectorXd());
      ASSERT_EQ(solver.rank(), m);
      const Eigen::MatrixXd J_pinv = J.transpose() * (J * J.transpose()).inverse();  // independent reference
      EXPECT_LE((Eigen::MatrixXd(solver.pseudo_inverse()) - J_pinv).norm(), 1e-9 * J_pinv.norm());
      EXPECT_LE((J * dq0 - e).norm(), 1e-9 * e.norm());  // J J^# e = e

      const Eigen::MatrixXd P = solver.null_space_projector();
      EXPECT_LE((P * P - P).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LE((P - P.transpose()).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LE((J * P * z).norm(), 1e-9 * z.norm());
      EXPECT_NEAR(P.trace(), static_cast<double>(n - m), 1e-9);

      const Eigen::VectorXd dq = solver.solve(J, e, z);
      EXPECT_LE((J * dq - J * dq0).norm(), 1e-9 * (1.0 + e.norm()));  // q_n leaves the task alone
      EXPECT_LE((dq - dq0 - (Eigen::MatrixXd::Identity(n, n) - J_pinv * J) * z).norm(), 1e-9 * (1.0 + z.norm()));
    }
  }
}

TEST(TaskSolver, DampingChangesNothingAwayFromSingularities) {
  std::mt19937_64 rng(43);
  Eigen::VectorXd sigma(5);
  sigma << 9.0, 5.0, 3.0, 2.0, 1.0;
  const Eigen::MatrixXd J = with_singular_values(rng, 7, sigma);
  const Eigen::VectorXd e = random_vector(rng, 5), z = random_vector(rng, 7);
  servo::TaskSolver plain, with_damping(damped(0.5, 0.1));
  const Eigen::VectorXd a = plain.solve(J, e, z);
  const Eigen::VectorXd b = with_damping.solve(J, e, z);
  EXPECT_LE((a - b).norm(), 1e-12 * a.norm());
  EXPECT_EQ(with_damping.damping(), 0.0);
  EXPECT_NEAR(with_damping.sigma_min(), 1.0, 1e-12);
}

TEST(TaskSolver, RankDropIsReportedAndTheProjectorStaysExact) {
  std::mt19937_64 rng(47);
  Eigen::VectorXd sigma(5);
  sigma << 4.0, 2.0, 1.0, 0.0, 0.0;
  const Eigen::MatrixXd J = with_singular_values(rng, 7, sigma);
  const Eigen::VectorXd e = random_vector(rng, 5), z = random_vector(rng, 7);
  for (const servo::TaskSolver::Params& params : {servo::TaskSolver::Params(), damped(0.5, 0.2)}) {
    servo::TaskSolver solver(params);
    const Eigen::VectorXd dq = solver.solve(J, e, z);
    EXPECT_EQ(solver.rank(), 3);
    EXPECT_LE(solver.sigma_min(), 1e-12);
    EXPECT_TRUE(dq.allFinite());
    const Eigen::MatrixXd P = solver.null_space_projector();
    EXPECT_LE((P * P - P).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE((P - P.transpose()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE((J * P * z).norm(), 1e-9 * z.norm());
    EXPECT_NEAR(P.trace(), 4.0, 1e-9);
    // The reachable part of e (its projection on range(J)) is achieved exactly.
    const Eigen::MatrixXd Q = J * solver.pseudo_inverse();
    const Eigen::VectorXd reachable = Q * e;
    EXPECT_LE((J * dq - reachable).norm(), 1e-9 * e.norm());
  }
}

TEST(TaskSolver, ProjectorIsExactWhileDampingIsActive) {
  std::mt19937_64 rng(53);
  Eigen::VectorXd sigma(3);
  sigma << 3.0, 1.0, 0.05;  // inside the band
  const Eigen::MatrixXd J = with_singular_values(rng, 7, sigma);
  const Eigen::VectorXd e = random_vector(rng, 3), z = random_vector(rng, 7);
  servo::TaskSolver solver(damped(0.2, 0.1));
  const Eigen::VectorXd dq = solver.solve(J, e, z);
  EXPECT_EQ(solver.rank(), 3);
  const double lambda2 = 0.01 * (1.0 - 0.25 * 0.25);
  EXPECT_NEAR(solver.damping(), std::sqrt(lambda2), 1e-12);
  const Eigen::MatrixXd P = solver.null_space_projector();
  EXPECT_LE((P * P - P).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE((P - P.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE((J * P * z).norm(), 1e-9 * z.norm());
  // Damped inverse: J^# = V diag(σ/(σ² + λ²)) Uᵀ, written out from a reference SVD.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
  Eigen::VectorXd f(3);
  f << 1.0 / 3.0, 1.0, 0.05 / (0.05 * 0.05 + lambda2);
  const Eigen::MatrixXd expected = svd.matrixV() * f.asDiagonal() * svd.matrixU().transpose();
  EXPECT_LE((Eigen::MatrixXd(solver.pseudo_inverse()) - expected).norm(), 1e-9 * expected.norm());
  EXPECT_LE((dq - expected * e - P * z).norm(), 1e-9 * (e.norm() + z.norm()));
}

TEST(TaskSolver, DampedCommandIsContinuousThroughASingularity) {
  // J(t) has singular values (3, 1, |t|): t sweeps through 0, where the rank drops.
  std::mt19937_64 rng(59);
  const Eigen::MatrixXd U = random_matrix(rng, 3, 3).householderQr().householderQ();
  const Eigen::MatrixXd V = random_matrix(rng, 7, 7).householderQr().householderQ();
  const Eigen::VectorXd e = random_vector(rng, 3);
  auto J_at = [&](double t) {
    Eigen::Vector3d s(3.0, 1.0, t);
    return Eigen::MatrixXd(U * s.asDiagonal() * V.leftCols(3).transpose());
  };
  auto largest_step = [&](const servo::TaskSolver::Params& params, bool& saw_rank_drop) {
    servo::TaskSolver solver(params);
    Eigen::VectorXd previous;
    double largest = 0.0;
    saw_rank_drop = false;
    for (int k = -200; k <= 200; ++k) {
      const double t = 1e-3 * k;  // passes exactly through 0
      const Eigen::VectorXd dq = solver.solve(J_at(t), e, Eigen::VectorXd());
      EXPECT_TRUE(dq.allFinite());
      if (solver.rank() < 3) saw_rank_drop = true;
      if (previous.size() > 0) largest = std::max(largest, (dq - previous).norm());
      previous = dq;
    }
    return largest;
  };
  bool drop_damped = false, drop_plain = false;
  const double lambda_max = 0.1;
  const double damped_step = largest_step(damped(0.1, lambda_max), drop_damped);
  const double plain_step = largest_step(servo::TaskSolver::Params(), drop_plain);
  EXPECT_TRUE(drop_damped);
  EXPECT_TRUE(drop_plain);
  // |d f/dσ| <= 1/λ_max² for the damped factor: Δdq <= Δσ |e| / λ_max² (+ the other rows' share).
  EXPECT_LE(damped_step, 1e-3 * e.norm() / (lambda_max * lambda_max) * 1.5);
  EXPECT_GT(plain_step, 50.0 * damped_step);  // without damping the command jumps (1/σ)
}

TEST(TaskSolver, RejectsBadInputAndParams) {
  servo::TaskSolver solver;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  SM_EXPECT_INVALID((void)solver.pseudo_inverse(), "TaskSolver::pseudo_inverse", "solver");
  SM_EXPECT_INVALID((void)solver.null_space_projector(), "TaskSolver::null_space_projector", "solver");
  const Eigen::MatrixXd J = Eigen::MatrixXd::Ones(3, 7);
  SM_EXPECT_INVALID(solver.solve(Eigen::MatrixXd(0, 7), Eigen::VectorXd(), Eigen::VectorXd()), "TaskSolver::solve", "J",
                    "rows");
  SM_EXPECT_INVALID(solver.solve(Eigen::MatrixXd::Ones(7, 7), Eigen::VectorXd::Ones(7), Eigen::VectorXd()),
                    "TaskSolver::solve", "J", "rows");
  SM_EXPECT_INVALID(solver.solve(Eigen::MatrixXd::Ones(3, 17), Eigen::VectorXd::Ones(3), Eigen::VectorXd()),
                    "TaskSolver::solve", "J", "columns");
  SM_EXPECT_INVALID(solver.solve(J, Eigen::VectorXd::Ones(2), Eigen::VectorXd()), "TaskSolver::solve", "e");
  SM_EXPECT_INVALID(solver.solve(J, Eigen::VectorXd::Ones(3), Eigen::VectorXd::Ones(6)), "TaskSolver::solve", "z");
  Eigen::MatrixXd J_nan = J;
  J_nan(2, 5) = nan;
  SM_EXPECT_INVALID(solver.solve(J_nan, Eigen::VectorXd::Ones(3), Eigen::VectorXd()), "TaskSolver::solve", "J",
                    "(2, 5)");
  SM_EXPECT_INVALID(solver.solve(J, Eigen::VectorXd::Constant(3, nan), Eigen::VectorXd()), "TaskSolver::solve", "e");
  SM_EXPECT_INVALID(solver.solve(J, Eigen::VectorXd::Ones(3), Eigen::VectorXd::Constant(7, nan)), "TaskSolver::solve",
                    "z");

  servo::TaskSolver::Params p;
  p.singular_threshold = -1.0;
  SM_EXPECT_INVALID((void)servo::TaskSolver{p}, "TaskSolver::Params::validate", "singular_threshold");
  p = servo::TaskSolver::Params();
  p.singular_threshold = nan;
  SM_EXPECT_INVALID((void)servo::TaskSolver{p}, "TaskSolver::Params::validate", "singular_threshold");
  SM_EXPECT_INVALID((void)servo::TaskSolver{damped(1e-7, 0.1)}, "TaskSolver::Params::validate", "damping_band");
  SM_EXPECT_INVALID((void)servo::TaskSolver{damped(0.1, 0.0)}, "TaskSolver::Params::validate", "max_damping");
  SM_EXPECT_INVALID((void)servo::TaskSolver{damped(0.1, -1.0)}, "TaskSolver::Params::validate", "max_damping");
}
