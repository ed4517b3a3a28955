// Inverse dynamics against independent oracles:
//  - Orocos KDL's ChainIdSolver_RNE built from the same parameters (a peer RNEA);
//  - Bullet's btMultiBody (Featherstone's articulated-body algorithm, a different algorithm):
//    its forward dynamics inverted column by column gives Bullet's own inverse dynamics;
//  - the reference torques of Gaz et al.'s closed-form model ([gaz2019]: the authors' model, run outside this repository);
//  - physics: M symmetric positive definite, the power balance dE/dt = qd^T (tau - tau_f);
//  - AD derivatives against finite differences.
#include "robot/bullet_panda.hpp"
#include "robot/dynamics.hpp"
#include "robot/trajectory.hpp"

#include "tests/support/panda.hpp"

#include <gtest/gtest.h>
#include <kdl/chain.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace dynzone::robot {
namespace {

using test::panda;

KDL::Chain kdl_chain(const Model& m) {
  KDL::Chain chain;
  for (int i = 0; i < kNumJoints; ++i) {
    const Joint& j = m.joints[i];
    const Eigen::Matrix3d& R = j.R_ParentChild;
    const KDL::Frame origin(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
                            KDL::Vector(j.p_ParentChild_m.x(), j.p_ParentChild_m.y(), j.p_ParentChild_m.z()));
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), origin));
    const LinkInertia& l = m.links[i];
    const Eigen::Matrix3d& I = l.I_Com_kgm2;
    const KDL::RigidBodyInertia inertia(l.mass_kg, KDL::Vector(l.p_LinkCom_m.x(), l.p_LinkCom_m.y(), l.p_LinkCom_m.z()),
                                        KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)));
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::Identity(), inertia));
  }
  return chain;
}

Vector7d kdl_tau(KDL::ChainIdSolver_RNE& solver, const Vector7d& q, const Vector7d& qd, const Vector7d& qdd) {
  KDL::JntArray kq(kNumJoints), kqd(kNumJoints), kqdd(kNumJoints), tau(kNumJoints);
  kq.data = q;
  kqd.data = qd;
  kqdd.data = qdd;
  KDL::Wrenches f_ext(kNumJoints * 2, KDL::Wrench::Zero());
  EXPECT_GE(solver.CartToJnt(kq, kqd, kqdd, f_ext, tau), 0);
  return tau.data;
}

/// Bullet's inverse dynamics from its forward dynamics: qdd(tau) = A tau + b is affine, so
/// tau = A^-1 (qdd - b) with A's columns from unit torques.
Vector7d bullet_tau(BulletPanda& plant, const Vector7d& q, const Vector7d& qd, const Vector7d& qdd) {
  plant.set_state(q, qd);
  const Vector7d b = plant.forward_dynamics(Vector7d::Zero());
  Matrix7d A;
  for (int j = 0; j < kNumJoints; ++j) A.col(j) = plant.forward_dynamics(Vector7d::Unit(j)) - b;
  return A.partialPivLu().solve(qdd - b);
}

TEST(Dynamics, MatchesKdlOn1000RandomStates) {
  const Model& m = panda();
  const KDL::Chain chain = kdl_chain(m);
  KDL::ChainIdSolver_RNE solver(chain, KDL::Vector(m.gravity_Base_mps2.x(), m.gravity_Base_mps2.y(), m.gravity_Base_mps2.z()));
  std::mt19937_64 rng(21);
  double worst = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Vector7d q = test::random_q(rng), qd = test::random_qd(rng), qdd = test::random_qdd(rng);
    const Vector7d ours = inverse_dynamics<double>(m, q, qd, qdd, DynamicsTerms{true, true, false});
    worst = std::max(worst, (ours - kdl_tau(solver, q, qd, qdd)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-9) << "largest difference " << worst << " Nm";
}

TEST(Dynamics, MatchesBulletOn1000RandomStates) {
  const Model& m = panda();
  BulletPanda plant(m);
  std::mt19937_64 rng(22);
  double worst = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Vector7d q = test::random_q(rng), qd = test::random_qd(rng), qdd = test::random_qdd(rng);
    // The plant applies friction itself, so compare against the full eq. (8).
    const Vector7d ours = inverse_dynamics<double>(m, q, qd, qdd);
    worst = std::max(worst, (ours - bullet_tau(plant, q, qd, qdd)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-9) << "largest difference " << worst << " Nm";
}

TEST(Dynamics, BulletForwardDynamicsInvertsOurs) {
  const Model& m = panda();
  BulletPanda plant(m);
  std::mt19937_64 rng(23);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector7d q = test::random_q(rng), qd = test::random_qd(rng), qdd = test::random_qdd(rng);
    plant.set_state(q, qd);
    const Vector7d back = plant.forward_dynamics(inverse_dynamics<double>(m, q, qd, qdd));
    EXPECT_LT((back - qdd).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial;
  }
}

struct GazReference {
  Vector7d q, g, diag_M, Cqd, tau;
};

// Reference outputs of Gaz et al.'s closed-form model ([gaz2019]: the authors' model, run outside this repository), built from the
// identified base parameters, not from the per-link parameters we use: hence the tolerances
// suggested there (gravity ~0.2 Nm, M ~5 %).
std::vector<GazReference> gaz_references() {
  std::vector<GazReference> refs(3);
  refs[0].q << 0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4;
  refs[0].g << 0.00000, -1.73876, -0.66826, 18.52398, 0.71581, 1.67137, 0.00000;
  refs[0].diag_M << 0.43542, 1.44683, 0.86854, 0.78451, 0.00946, 0.02619, 0.00127;
  refs[0].Cqd << 0.12026, -1.02474, -0.09864, 0.08113, 0.00566, -0.04496, 0.00872;
  refs[0].tau << 0.92291, -5.90792, 0.35640, 21.35983, 0.32670, 2.04680, -0.27704;
  refs[1].q << 0.5, 0.3, -0.4, -1.8, 0.6, 1.9, -0.7;
  refs[1].g << 0.00000, -32.48873, -2.76233, 18.72662, 0.62078, 1.35924, -0.02602;
  refs[1].diag_M << 1.67079, 2.08229, 1.18962, 0.81202, 0.00985, 0.02394, 0.00127;
  refs[1].Cqd << -0.11048, -1.15531, -0.14691, -0.06197, 0.00142, -0.02587, -0.00173;
  refs[1].tau << 2.47295, -37.75383, -0.93835, 21.90616, 0.20235, 1.68280, -0.32898;
  refs[2].q << 0, 0, 0, -M_PI / 2, 0, M_PI / 2, M_PI / 4;
  refs[2].g << 0.00000, -25.21196, 0.00000, 18.52398, 0.71581, 1.67137, 0.00000;
  refs[2].diag_M << 1.15531, 2.41137, 1.12610, 0.78451, 0.00946, 0.02619, 0.00127;
  refs[2].Cqd << -0.36378, -1.37375, -0.36130, 0.16043, -0.00450, -0.05090, 0.01202;
  refs[2].tau << 1.52515, -31.70281, 1.63724, 21.92681, 0.35523, 2.08028, -0.27456;
  return refs;
}

TEST(Dynamics, GazReferenceTorques) {
  const Model& m = panda();
  Vector7d qd, qdd, tau_f;
  qd << 0.5, -0.4, 0.3, 0.6, -0.8, 1.0, -1.2;
  qdd << 1, -1, 0.5, 2, -1.5, 1, 3;
  tau_f << 0.21308, -0.45865, 0.34842, 0.53970, -0.46394, 0.17853, -0.28763;
  // Friction is the same closed form on both sides: it must agree to the printed digits.
  EXPECT_LT((friction_torque<double>(m, qd) - tau_f).cwiseAbs().maxCoeff(), 1e-5);
  for (const GazReference& ref : gaz_references()) {
    const Vector7d g = gravity_torque(m, ref.q);
    EXPECT_LT((g - ref.g).cwiseAbs().maxCoeff(), 0.2) << "gravity at q = " << ref.q.transpose();
    const Vector7d dM = mass_matrix(m, ref.q).diagonal();
    for (int i = 0; i < kNumJoints; ++i) EXPECT_NEAR(dM[i], ref.diag_M[i], 0.05 * ref.diag_M.maxCoeff()) << "M(" << i << "," << i << ")";
    EXPECT_LT((coriolis_torque(m, ref.q, qd) - ref.Cqd).cwiseAbs().maxCoeff(), 0.15);
    EXPECT_LT((inverse_dynamics<double>(m, ref.q, qd, qdd) - ref.tau).cwiseAbs().maxCoeff(), 0.5);
  }
}

TEST(Dynamics, MassMatrixSymmetricPositiveDefinite) {
  std::mt19937_64 rng(24);
  for (int trial = 0; trial < 500; ++trial) {
    const Matrix7d M = mass_matrix(panda(), test::random_q(rng));
    EXPECT_EQ(Eigen::LLT<Matrix7d>(M).info(), Eigen::Success) << "trial " << trial;
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix7d>(M).eigenvalues().minCoeff(), 0.0);
  }
}

TEST(Dynamics, MassMatrixColumnsAreSymmetricBeforeSymmetrizing) {
  std::mt19937_64 rng(25);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector7d q = test::random_q(rng);
    Matrix7d raw;
    for (int j = 0; j < kNumJoints; ++j)
      raw.col(j) = inverse_dynamics<double>(panda(), q, Vector7d::Zero(), Vector7d::Unit(j), DynamicsTerms{false, false, false});
    EXPECT_LT((raw - raw.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Dynamics, PowerBalanceAlongAMotion) {
  // Along a smooth motion q(t), d/dt (T + V) = qd^T (tau - tau_f): the rigid-body part of the
  // torque does exactly the work that changes the mechanical energy.
  const Model& m = panda();
  std::mt19937_64 rng(26);
  for (int trial = 0; trial < 20; ++trial) {
    JointState a, b;
    a.q_rad = test::random_q(rng);
    b.q_rad = test::random_q(rng);
    a.qd_radps = 0.5 * test::random_qd(rng);
    const Quintic motion(a, b, 1.5);
    const double h = 1e-5;
    for (double t = 0.1; t < 1.45; t += 0.1) {
      const auto energy = [&](double tt) {
        const JointState s = motion.at(tt);
        return kinetic_energy_J(m, s.q_rad, s.qd_radps) + potential_energy_J(m, s.q_rad);
      };
      const double dE = (energy(t + h) - energy(t - h)) / (2 * h);
      const JointState s = motion.at(t);
      const Vector7d tau = inverse_dynamics<double>(m, s.q_rad, s.qd_radps, s.qdd_radps2);
      const double power = s.qd_radps.dot(tau - friction_torque<double>(m, s.qd_radps));
      EXPECT_NEAR(dE, power, 1e-5 * (1.0 + std::abs(power))) << "trial " << trial << " t " << t;
    }
  }
}

TEST(Dynamics, AutomaticDerivativeMatchesFiniteDifferences) {
  // d tau / d s along a direction (dq, dqd, dqdd), as the stop-time solver seeds it.
  const Model& m = panda();
  std::mt19937_64 rng(27);
  for (int trial = 0; trial < 500; ++trial) {
    const Vector7d q = test::random_q(rng), qd = test::random_qd(rng), qdd = test::random_qdd(rng);
    const Vector7d dq = test::random_qd(rng), dqd = test::random_qdd(rng), dqdd = test::random_qdd(rng);
    Vector7<Dual> qa, qda, qdda;
    for (int i = 0; i < kNumJoints; ++i) {
      qa[i] = Dual(q[i], Eigen::Matrix<double, 1, 1>(dq[i]));
      qda[i] = Dual(qd[i], Eigen::Matrix<double, 1, 1>(dqd[i]));
      qdda[i] = Dual(qdd[i], Eigen::Matrix<double, 1, 1>(dqdd[i]));
    }
    const Vector7<Dual> tau = inverse_dynamics<Dual>(m, qa, qda, qdda);
    const double h = 1e-6;
    const Vector7d fd = (inverse_dynamics<double>(m, q + h * dq, qd + h * dqd, qdd + h * dqdd) -
                         inverse_dynamics<double>(m, q - h * dq, qd - h * dqd, qdd - h * dqdd)) /
                        (2 * h);
    const Vector7d value = inverse_dynamics<double>(m, q, qd, qdd);
    for (int i = 0; i < kNumJoints; ++i) {
      EXPECT_NEAR(tau[i].value(), value[i], 1e-12);
      EXPECT_NEAR(tau[i].derivatives()[0], fd[i], 1e-5 * (1.0 + std::abs(fd[i]))) << "trial " << trial << " joint " << i;
    }
  }
}

}  // namespace
}  // namespace dynzone::robot
