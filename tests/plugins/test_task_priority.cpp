// The task-priority controller (plugins/planners/common): bell functions and the regularised
// pseudo-inverse on worked examples, the hierarchy on a 2-joint example, then >= 200 random
// reachable targets on the simulated Baxter arm, compared with plain damped least squares.
#include <crease/control/task_priority.hpp>
#include <crease/control/waypoints.hpp>
#include <crease/error.hpp>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

using namespace crease;
using namespace crease::control;
using robot::ArmModel;
using robot::SimulatedArm;

namespace {
ArmModel right() { return robot::load_arm(CREASE_SOURCE_DIR "/robots/baxter/baxter.yaml", "right"); }

// Two tasks on a 2-joint "arm" given directly as Jacobians.
class Fixed final : public Task {
 public:
  Fixed(Matrix J, Vector xdot, Vector a) : J_(std::move(J)), x_(std::move(xdot)), a_(std::move(a)) {}
  std::string name() const override { return "fixed"; }
  void update(const State&, Matrix& J, Vector& xdot, Vector& a) const override { J = J_; xdot = x_; a = a_; }
  Matrix J_;
  Vector x_, a_;
};

Vector solve_two(double activation_first) {
  std::vector<std::unique_ptr<Task>> t;
  t.push_back(std::make_unique<Fixed>((Matrix(1, 2) << 1, 0).finished(), Vector::Constant(1, 1.0), Vector::Constant(1, activation_first)));
  t.push_back(std::make_unique<Fixed>((Matrix(1, 2) << 1, 1).finished(), Vector::Constant(1, 3.0), Vector::Ones(1)));
  t.push_back(std::make_unique<Fixed>(Matrix::Identity(2, 2), Vector::Zero(2), Vector::Ones(2)));
  TaskPriorityController c(std::move(t), SolverOptions{});
  ArmModel dummy;
  dummy.joints.resize(2);
  State s;
  s.q = Vector::Zero(2);
  s.model = &dummy;
  return c.solve(s);
}

struct Target {
  Eigen::Isometry3d pose;
  Vector q;
};
// Reachable by construction (FK of a random configuration 0.2 rad inside the limits), kept when
// in front of the robot where the bin and the machine are.
std::vector<Target> random_targets(const ArmModel& m, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<Target> out;
  while (static_cast<int>(out.size()) < count) {
    Vector q(m.dof());
    for (int i = 0; i < m.dof(); ++i) {
      const auto& j = m.joints[static_cast<std::size_t>(i)];
      q[i] = std::uniform_real_distribution<double>(j.lower + 0.2, j.upper - 0.2)(rng);
    }
    const Eigen::Isometry3d X = m.forward(q);
    const Eigen::Vector3d p = X.translation();
    const bool front = p.x() > 0.45 && p.x() < 1.0 && p.y() > -0.7 && p.y() < 0.2 && p.z() > -0.35 && p.z() < 0.35;
    // Grasps come from above or from the front: the approach axis points down or forward.
    const bool approach_ok = X.linear().col(2).z() < -0.3 || X.linear().col(2).x() > 0.5;
    if (front && approach_ok) out.push_back({X, q});
  }
  return out;
}

Vector neutral() {
  Vector q(7);
  q << 0.0, -0.55, 0.0, 1.28, 0.0, 0.26, 0.0;  // Baxter's untucked pose
  return q;
}
}  // namespace

TEST(TaskPriority, BellFunctionsOnWorkedExamples) {
  EXPECT_DOUBLE_EQ(bell_down(-1, 0, 1), 1.0);
  EXPECT_DOUBLE_EQ(bell_down(0, 0, 1), 1.0);
  EXPECT_NEAR(bell_down(0.25, 0, 1), 0.5 * (1 + std::cos(M_PI / 4)), 1e-15);
  EXPECT_NEAR(bell_down(0.5, 0, 1), 0.5, 1e-15);
  EXPECT_DOUBLE_EQ(bell_down(1, 0, 1), 0.0);
  EXPECT_DOUBLE_EQ(bell_down(2, 0, 1), 0.0);
  EXPECT_NEAR(bell_down(0.75, 1, 0), 0.5 * (1 + std::cos(M_PI / 4)), 1e-15) << "mirrored ramp";
  // Continuous and flat at both ends (C1): the derivative vanishes at the thresholds.
  EXPECT_NEAR((bell_down(1e-6, 0, 1) - 1.0) / 1e-6, 0.0, 1e-4);
  EXPECT_NEAR(bell_down(1 - 1e-6, 0, 1) / 1e-6, 0.0, 1e-4);
}

TEST(TaskPriority, RegularisedPseudoInverseOnWorkedExamples) {
  Matrix M = Matrix::Zero(2, 2);
  M(0, 0) = 2.0;
  M(1, 1) = 0.005;
  const Matrix P = regularised_pinv(M, 0.01, 0.01);
  EXPECT_NEAR(P(0, 0), 0.5, 1e-12) << "above the threshold: the plain inverse";
  // s = 0.005: p = 0.01 * bell(0.005; 0, 0.01) = 0.005 -> 0.005 / (0.005^2 + 0.005) = 0.99502...
  EXPECT_NEAR(P(1, 1), 0.005 / (0.005 * 0.005 + 0.005), 1e-12);
  EXPECT_LT(P(1, 1), 1.0) << "instead of 200";
  const Matrix Z = regularised_pinv(Matrix::Zero(3, 2), 0.01, 0.01);
  EXPECT_TRUE(Z.isZero()) << "a zero matrix has a zero pseudo-inverse";
  Matrix R(3, 3);
  R << 2, 1, 0, 1, 3, 1, 0, 1, 4;
  EXPECT_LT((regularised_pinv(R, 0.01, 0.01) - R.inverse()).norm(), 1e-12);
}

TEST(TaskPriority, HierarchyRespectsPriorityAndActivationIsContinuous) {
  // q1dot = 1 first, then q1dot + q2dot = 3 with what is left: (1, 2).
  EXPECT_LT((solve_two(1.0) - Eigen::Vector2d(1, 2)).norm(), 1e-3);
  // First task inactive: the minimum-norm solution of the second, (1.5, 1.5).
  EXPECT_LT((solve_two(0.0) - Eigen::Vector2d(1.5, 1.5)).norm(), 1e-3);
  // In between, the solution moves continuously from one to the other.
  Vector previous = solve_two(0.0);
  for (double a = 0.05; a <= 1.0001; a += 0.05) {
    const Vector now = solve_two(a);
    EXPECT_LT((now - previous).norm(), 0.15) << "jump at activation " << a;
    previous = now;
  }
}

TEST(TaskPriority, ControllerFileIsStrict) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto good = (dir / "crease_tp_good.yaml").string(), bad = (dir / "crease_tp_bad.yaml").string();
  std::ofstream(good) << "solver: {pinv_threshold: 0.01, pinv_lambda: 0.01, eta: 1}\ntasks:\n  - {type: end_effector, position_gain: 2, orientation_gain: 2}\n"
                         "  - {type: velocity_minimisation}\n";
  EXPECT_EQ(load_controller(good).tasks().size(), 2u);
  std::ofstream(bad) << "solver: {pinv_threshold: 0.01, pinv_lambda: 0.01, eta: 1}\ntasks:\n  - {type: end_effector, position_gain: 2}\n";
  try {
    load_controller(bad);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("orientation_gain"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("crease_tp_bad.yaml:3:"), std::string::npos) << e.what();
  }
  EXPECT_EQ(load_controller(CREASE_SOURCE_DIR "/plugins/planners/grasp_waypoints/task_priority.yaml").tasks().size(), 5u);
}

TEST(TaskPriority, ConvergesOnRandomReachableTargetsWithinLimits) {
  const ArmModel m = right();
  const auto targets = random_targets(m, 200, 11);
  const char* alt = std::getenv("CREASE_TP_FILE");  // to compare hierarchies by hand
  const TaskPriorityController controller =
      load_controller(alt ? alt : CREASE_SOURCE_DIR "/plugins/planners/grasp_waypoints/task_priority.yaml");
  struct Stats { int reached = 0, violations = 0, stops = 0, smooth = 0; double time = 0, worst_ratio = 0, worst_step = 0, worst_raw = 0; };
  Stats tp, dls;
  for (const auto& t : targets) {
    for (Method method : {Method::task_priority, Method::damped_least_squares}) {
      SimulatedArm arm(m, neutral(), 100);
      const auto r = reach(arm, t.pose, &controller, method);
      Stats& s = method == Method::task_priority ? tp : dls;
      s.reached += r.reached;
      s.violations += r.limit_violations > 0;
      s.stops += arm.limit_stops() > 0;
      if (r.reached) s.time += r.time_s;
      s.worst_ratio = std::max(s.worst_ratio, r.max_velocity_ratio);
      s.worst_step = std::max(s.worst_step, r.max_velocity_step);
      s.worst_raw = std::max(s.worst_raw, r.raw_max_velocity_step);
      s.smooth += r.raw_max_velocity_step < 0.5;
      if (method == Method::task_priority && !r.reached && std::getenv("CREASE_TP_VERBOSE"))
        std::printf("  not reached: %s\n", r.reason.c_str());
      if (method == Method::task_priority) {
        EXPECT_EQ(arm.velocity_clamps(), 0) << "the controller itself keeps the velocity limits";
        for (const auto& q : r.trajectory)
          for (int i = 0; i < 7; ++i) {
            ASSERT_GE(q[i], m.joints[static_cast<std::size_t>(i)].lower - 1e-12);
            ASSERT_LE(q[i], m.joints[static_cast<std::size_t>(i)].upper + 1e-12);
          }
        if (r.reached) {
          EXPECT_LT(r.position_error_m, 0.002);
          EXPECT_LT(r.orientation_error_rad, M_PI / 180);
        }
      }
    }
  }
  const double n = static_cast<double>(targets.size());
  std::printf("task_priority: %d/%zu reached, mean %.2f s, %d runs with a limit violation, %d with the arm stopped at a limit, "
              "max |qdot|/vmax %.2f, max velocity step %.3f rad/s (controller output: %.3f; %d runs below 0.5)\n",
              tp.reached, targets.size(), tp.time / std::max(1, tp.reached), tp.violations, tp.stops, tp.worst_ratio, tp.worst_step,
              tp.worst_raw, tp.smooth);
  std::printf("damped_least_squares: %d/%zu reached, mean %.2f s, %d runs with a limit violation, %d with the arm stopped at a limit, "
              "max |qdot|/vmax %.2f, max velocity step %.3f rad/s (controller output: %.3f; %d runs below 0.5)\n",
              dls.reached, targets.size(), dls.time / std::max(1, dls.reached), dls.violations, dls.stops, dls.worst_ratio, dls.worst_step,
              dls.worst_raw, dls.smooth);
  EXPECT_GE(tp.reached, 0.95 * n);
  EXPECT_EQ(tp.violations, 0) << "the joint-limit task keeps every joint inside its limits";
  EXPECT_LE(tp.worst_ratio, 1.0 + 1e-9);
  EXPECT_LE(tp.worst_step, 20.0 * 0.01 + 1e-9) << "commanded steps stay within the 20 rad/s^2 bound";
  EXPECT_GE(tp.smooth, 0.9 * n) << "the controller's own output changes by < 0.5 rad/s per 10 ms step in most runs";
}

TEST(TaskPriority, TargetsBeyondReachEndWithAClearResult) {
  const ArmModel m = right();
  const TaskPriorityController controller = default_controller();
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(2.5, -0.3, 0.1);
  SimulatedArm arm(m, neutral(), 100);
  const auto r = reach(arm, far, &controller, Method::task_priority);
  EXPECT_FALSE(r.reached);
  EXPECT_EQ(r.reason.rfind("unreachable", 0), 0u) << r.reason;
  EXPECT_EQ(r.trajectory.size(), 0u) << "refused before moving";
  // Inside the summed link lengths but not reachable with this orientation: it stalls and says so.
  Eigen::Isometry3d behind = Eigen::Isometry3d::Identity();
  behind.translation() = Eigen::Vector3d(-0.6, -0.9, 0.0);
  SimulatedArm arm2(m, neutral(), 100);
  const auto r2 = reach(arm2, behind, &controller, Method::task_priority);
  EXPECT_FALSE(r2.reached);
  EXPECT_TRUE(r2.reason.rfind("unreachable", 0) == 0 || r2.reason.rfind("timeout", 0) == 0) << r2.reason;
  for (const auto& q : r2.trajectory)
    for (int i = 0; i < 7; ++i) ASSERT_LE(q[i], m.joints[static_cast<std::size_t>(i)].upper + 1e-12);
}

// A task motion that must go as far as the arm can (a load into a drum deeper than the arm
// reaches): the way-point beyond reach is not refused, the arm goes toward it along the segment
// and stops within the summed link lengths. (From there, at full stretch, the arm cannot pull
// straight back: the radial direction is the singular one; the load planner rehearses shallower
// loads instead of relying on it.)
TEST(TaskPriority, WaypointsBeyondReachAreTrackedAsFarAsTheArmGoes) {
  const ArmModel m = right();
  const TaskPriorityController controller = default_controller();
  SimulatedArm arm(m, neutral(), 100);
  const Eigen::Isometry3d start = m.forward(neutral());
  Eigen::Isometry3d near = start, far = start;
  near.translation() += Eigen::Vector3d(-0.05, 0.0, 0.05);
  far.translation() += Eigen::Vector3d(2.0, 0.0, 0.0);  // 2 m out: beyond any Baxter reach
  ASSERT_TRUE(within_reach(m, near.translation()));
  ASSERT_FALSE(within_reach(m, far.translation()));
  const auto t = track_waypoints(arm, {{"near", near}, {"far", far}}, controller);
  ASSERT_EQ(t.waypoints.size(), 2u);
  EXPECT_TRUE(t.waypoints[0].reached) << t.waypoints[0].reason;
  EXPECT_FALSE(t.waypoints[0].clipped);
  EXPECT_FALSE(t.waypoints[1].reached);
  EXPECT_TRUE(t.waypoints[1].clipped) << t.waypoints[1].reason;
  EXPECT_NE(t.waypoints[1].reason.find("beyond reach"), std::string::npos) << t.waypoints[1].reason;
  EXPECT_FALSE(t.complete);
  // Toward the far way-point: farther out than the near one, short of the far one by what the
  // arm cannot reach, and within the summed link lengths from the shoulder.
  const Eigen::Vector3d stop = t.endpoint[t.waypoints[1].end_index].translation();
  double dist = 0, max_reach = 0;
  within_reach(m, stop, &dist, &max_reach);
  EXPECT_LE(dist, max_reach);
  EXPECT_GT(stop.x(), near.translation().x() + 0.1) << "it went out toward the far way-point";
  EXPECT_NEAR(t.waypoints[1].position_error_m, (far.translation() - stop).norm(), 1e-9);
  // One sample per control period, the joints with them, no jumps (0.25 m/s reference at 100 Hz).
  ASSERT_EQ(t.endpoint.size(), t.joints.size());
  EXPECT_DOUBLE_EQ(t.period_s, 0.01);
  for (std::size_t i = 1; i < t.endpoint.size(); ++i)
    ASSERT_LT((t.endpoint[i].translation() - t.endpoint[i - 1].translation()).norm(), 0.02) << "sample " << i;
  EXPECT_EQ(t.waypoints[1].end_index, t.endpoint.size() - 1);
  EXPECT_GT(t.waypoints[0].end_index, 0u);
  EXPECT_LT(t.waypoints[0].end_index, t.waypoints[1].end_index);
}
