#pragma once
// Task-priority redundancy resolution (the iCAT scheme of Simetti and Casalino, the paper's
// eq. 3-4; ../shared/docs/method.md section 6): tasks in priority order, each with a Jacobian,
// a reference rate and a diagonal activation, solved by activation-weighted, regularised least
// squares so that tasks switching on and off give continuous joint velocities.
#include <crease/robot/arm.hpp>
#include <memory>
#include <string>
#include <vector>

namespace crease::control {

using robot::Matrix;
using robot::Vector;

/// Smooth cosine ramp: 1 for x <= x0, 0 for x >= x1 (or the mirror when x0 > x1), C1 in between.
double bell_down(double x, double x0, double x1);

/// RegPinv(M): M's pseudo-inverse with each singular value s replaced by s / (s^2 + p(s)),
/// p(s) = lambda * bell_down(s, 0, threshold): no change above the threshold, damped below.
Matrix regularised_pinv(const Matrix& M, double threshold, double lambda);

/// What every task sees at a control step.
struct State {
  Vector q;
  const robot::ArmModel* model = nullptr;
  Eigen::Isometry3d goal = Eigen::Isometry3d::Identity();  // end-effector reference pose
  Eigen::Matrix<double, 6, 1> goal_twist = Eigen::Matrix<double, 6, 1>::Zero();  // feed-forward
};

class Task {
 public:
  virtual ~Task() = default;
  virtual std::string name() const = 0;
  /// Fills the Jacobian J (m x n), reference rate xdot (m) and activations a (m, in [0, 1]).
  virtual void update(const State& s, Matrix& J, Vector& xdot, Vector& a) const = 0;
};

/// Keeps each joint `band` away from its limits: active (bell-shaped) inside the band.
std::unique_ptr<Task> joint_limits_task(double band, double gain);
/// 6D end-effector pose: linear and angular error times gains plus the feed-forward twist.
std::unique_ptr<Task> end_effector_task(double position_gain, double orientation_gain);
/// Elbow height above `min_height` (base z): active (bell-shaped) within `band` above it.
std::unique_ptr<Task> elbow_height_task(double min_height, double band, double gain);
/// Manipulability sqrt(det(J J^T)) of the end-effector: pushed up when below `threshold`,
/// fully active at `threshold - band`.
std::unique_ptr<Task> manipulability_task(double threshold, double band, double gain);
/// Joint-velocity minimisation (xdot = 0, always active): uses what the tasks above leave.
std::unique_ptr<Task> velocity_minimisation_task();

struct SolverOptions {
  double pinv_threshold = 1e-4;  // singular values of X^T A X (squared) below are regularised
  double pinv_lambda = 1e-4;
  double eta = 1.0;              // weight of the (I - Q) term
};

/// The hierarchy: tasks from highest to lowest priority.
class TaskPriorityController {
 public:
  TaskPriorityController(std::vector<std::unique_ptr<Task>> tasks, SolverOptions options);
  /// Joint velocities for this state (not yet scaled to the velocity limits).
  Vector solve(const State& s) const;
  const std::vector<std::unique_ptr<Task>>& tasks() const { return tasks_; }

 private:
  std::vector<std::unique_ptr<Task>> tasks_;
  SolverOptions options_;
};

/// Builds a hierarchy from YAML: `solver: {pinv_threshold, pinv_lambda, eta}` and `tasks:` a
/// list, highest priority first, of `{type: joint_limits|end_effector|elbow_height|
/// manipulability|velocity_minimisation, ...gains}`. Strict: unknown or missing keys are errors.
TaskPriorityController load_controller(const std::string& yaml_file);
TaskPriorityController default_controller();

/// Plain damped least squares on the end-effector task only (the comparison baseline).
Vector damped_least_squares(const State& s, double position_gain, double orientation_gain, double damping);

/// Pose error (position, axis-angle orientation) of `goal` relative to `current`, base frame.
Eigen::Matrix<double, 6, 1> pose_error(const Eigen::Isometry3d& current, const Eigen::Isometry3d& goal);

/// Uniformly scales qdot so that no joint exceeds its velocity limit (keeps the direction).
Vector scale_to_limits(const Vector& qdot, const Vector& max_velocity);

/// Drives `arm` to `goal` along a straight-line / slerp reference with a cubic time scaling,
/// until within `tol_m` and `tol_rad`, or stalled, or timed out. Commands are scaled to the
/// velocity limits and their change per step bounded by `max_acceleration` (rad/s^2).
struct ReachResult {
  bool reached = false;
  std::string reason;
  double time_s = 0, position_error_m = 0, orientation_error_rad = 0;
  double max_velocity_ratio = 0;   // max |qdot_i| / vmax_i over the run
  double max_velocity_step = 0;    // commanded: max |qdot(t) - qdot(t-1)|_inf between steps (rad/s)
  double raw_max_velocity_step = 0;  // the same for the controller's output before the acceleration bound
  int limit_violations = 0;        // steps where a commanded motion would leave a joint limit
  std::vector<Vector> trajectory;
};
enum class Method { task_priority, damped_least_squares };
ReachResult reach(robot::ArmDriver& arm, const Eigen::Isometry3d& goal, const TaskPriorityController* controller,
                  Method method, double timeout_s = 10.0, double tol_m = 0.002, double tol_rad = 0.01745,
                  double max_acceleration = 20.0);

/// Conservative reach check: the target's distance from the shoulder against the summed link
/// lengths (so an unreachable target is refused before the arm moves).
bool within_reach(const robot::ArmModel& m, const Eigen::Vector3d& target, double* distance = nullptr, double* reach = nullptr);

}  // namespace crease::control
