// Baxter kinematics from robots/baxter/baxter.yaml: hand-computed poses, Jacobians against
// finite differences, the simulated arm's limits, strict description loading.
#include <crease/error.hpp>
#include <crease/robot/arm.hpp>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

using namespace crease;
using namespace crease::robot;

namespace {
ArmModel right() { return load_arm(CREASE_SOURCE_DIR "/robots/baxter/baxter.yaml", "right"); }
Vector random_q(const ArmModel& m, std::mt19937& rng) {
  Vector q(m.dof());
  for (int i = 0; i < m.dof(); ++i)
    q[i] = std::uniform_real_distribution<double>(m.joints[static_cast<std::size_t>(i)].lower, m.joints[static_cast<std::size_t>(i)].upper)(rng);
  return q;
}
}  // namespace

// Worked by hand from hardware.md's table (frames composed on paper, mount frame M):
// at q = 0 the links line up along M's x: x = 0.055695 + 0.069 + 0.102 + 0.26242 + 0.10359 +
// 0.2707 + 0.115975 + 0.16355 = 1.14293, z = 0.011038 + 0.27035 - 0.069 - 0.01 = 0.202388, and
// the tool's z (approach) is M's x. The elbow (e1's origin) is at (0.489115, 0, 0.212388); with
// e1 = pi/2 (its axis is M's y) the forearm (0.653815 along x, -0.01 along z) turns to point
// down: the endpoint is at (0.479115, 0, -0.441427).
namespace {
Eigen::Vector3d in_mount(const ArmModel& m, const Eigen::Vector3d& p_base) { return m.mount.inverse() * p_base; }
}  // namespace

TEST(Baxter, PosesMatchTheHandComputedChain) {
  const ArmModel m = right();
  ASSERT_EQ(m.dof(), 7);
  EXPECT_NEAR(m.mount.translation().y(), -0.219645, 1e-12);
  Vector q = Vector::Zero(7);
  const Eigen::Isometry3d X = m.forward(q);
  EXPECT_LT((in_mount(m, X.translation()) - Eigen::Vector3d(1.14293, 0, 0.202388)).norm(), 1e-9);
  EXPECT_LT((m.mount.linear().transpose() * X.linear().col(2) - Eigen::Vector3d::UnitX()).norm(), 1e-9);
  EXPECT_LT((in_mount(m, m.elbow(q)) - Eigen::Vector3d(0.489115, 0, 0.212388)).norm(), 1e-9);
  q[3] = M_PI / 2;
  EXPECT_LT((in_mount(m, m.forward(q).translation()) - Eigen::Vector3d(0.479115, 0, -0.441427)).norm(), 1e-9);
  // s0 = 0.5 turns the whole arm about the vertical through s0's axis.
  q.setZero();
  q[0] = 0.5;
  const Eigen::Vector3d axis_point = (m.mount * m.joints[0].origin).translation();
  const Eigen::Vector3d expected = axis_point + Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()) * (X.translation() - axis_point);
  EXPECT_LT((m.forward(q).translation() - expected).norm(), 1e-9);
}

TEST(Baxter, JacobiansMatchFiniteDifferences) {
  const ArmModel m = right();
  std::mt19937 rng(3);
  double worst = 0, worst_elbow = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const Vector q = random_q(m, rng);
    const Matrix J = m.jacobian(q), Je = m.elbow_jacobian(q);
    const Eigen::Isometry3d X = m.forward(q);
    const double h = 1e-7;
    for (int i = 0; i < 7; ++i) {
      Vector qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Eigen::Isometry3d Xp = m.forward(qp), Xm = m.forward(qm);
      const Eigen::Vector3d v = (Xp.translation() - Xm.translation()) / (2 * h);
      const Eigen::AngleAxisd dR(Xp.linear() * Xm.linear().transpose());
      const Eigen::Vector3d w = dR.axis() * dR.angle() / (2 * h);
      worst = std::max({worst, (v - J.block<3, 1>(0, i)).norm(), (w - J.block<3, 1>(3, i)).norm()});
      worst_elbow = std::max(worst_elbow, ((m.elbow(qp) - m.elbow(qm)) / (2 * h) - Je.col(i)).norm());
    }
    (void)X;
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_LT(worst_elbow, 1e-6);
}

TEST(Baxter, LeftArmMirrorsTheRight) {
  const ArmModel r = right(), l = load_arm(CREASE_SOURCE_DIR "/robots/baxter/baxter.yaml", "left");
  Vector q(7);
  q << 0.3, -0.5, 0.2, 1.2, -0.4, 0.9, 0.1;
  Vector qm = q;
  for (int i : {0, 2, 4, 6}) qm[i] = -q[i];  // joints about vertical-ish axes mirror in sign
  const Eigen::Vector3d pr = r.forward(q).translation(), pl = l.forward(qm).translation();
  EXPECT_NEAR(pr.x(), pl.x(), 1e-9);
  EXPECT_NEAR(pr.y(), -pl.y(), 1e-9);
  EXPECT_NEAR(pr.z(), pl.z(), 1e-9);
}

TEST(Baxter, SimulatedArmKeepsVelocityAndPositionLimits) {
  const ArmModel m = right();
  SimulatedArm arm(m, Vector::Zero(7), 100);
  Vector v = Vector::Constant(7, 10.0);
  for (int k = 0; k < 300; ++k) {
    arm.send_joint_velocities(v);
    arm.wait_period();
    for (int i = 0; i < 7; ++i) {
      ASSERT_LE(std::abs(arm.joint_velocities()[i]), m.joints[static_cast<std::size_t>(i)].max_velocity + 1e-9);
      ASSERT_LE(arm.joint_positions()[i], m.joints[static_cast<std::size_t>(i)].upper + 1e-12);
    }
  }
  EXPECT_GT(arm.velocity_clamps(), 0);
  EXPECT_GT(arm.limit_stops(), 0);
  EXPECT_NEAR(arm.joint_positions()[1], m.joints[1].upper, 1e-12);
}

TEST(Baxter, BrokenDescriptionsNameFileLineAndKey) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto bad = (dir / "crease_bad_robot.yaml").string();
  std::ofstream(bad) << "name: x\nbase_frame: base\ngripper: {}\narms:\n  right:\n    mount: {xyz: [0, 0, 0], rpy: [0, 0, 0]}\n"
                        "    joints: []\n    elbow_joint: e1\n    tool: {xyz: [0, 0, 0], rpy: [0, 0, 0], scale: 2}\n";
  try {
    load_arm(bad, "right");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("crease_bad_robot.yaml:9:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("scale"), std::string::npos) << msg;
  }
  EXPECT_THROW(load_arm(CREASE_SOURCE_DIR "/robots/baxter/baxter.yaml", "middle"), ConfigError);
  EXPECT_THROW(load_arm("no_such_robot", "right"), InputError);
}
