#pragma once
// Serial-arm kinematics from crease's robot description (robots/<name>/<name>.yaml), and the
// driver interface a real arm implements. Eigen only.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace crease::robot {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

struct Joint {
  std::string name;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // parent -> joint frame (rotation about its z)
  double lower = 0, upper = 0, max_velocity = 1;
};

/// One arm: mount, revolute joints, tool (end-effector) offset, elbow frame.
class ArmModel {
 public:
  std::string robot, arm;
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  std::vector<Joint> joints;
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  int elbow_joint = 3;  // the elbow frame is this joint's origin

  int dof() const { return static_cast<int>(joints.size()); }
  Vector lower() const;
  Vector upper() const;
  Vector max_velocity() const;
  /// End-effector pose in the base frame.
  Eigen::Isometry3d forward(const Vector& q) const;
  /// 6 x n geometric Jacobian of the end-effector (rows: linear, angular; base frame).
  Matrix jacobian(const Vector& q) const;
  Eigen::Vector3d elbow(const Vector& q) const;
  /// 3 x n position Jacobian of the elbow.
  Matrix elbow_jacobian(const Vector& q) const;
  /// Pose of every joint frame (after its rotation) and the tool, for drawing.
  std::vector<Eigen::Isometry3d> frames(const Vector& q) const;
};

/// URDF rpy (fixed axes x, y, z): R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Isometry3d origin_xyz_rpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);

/// Loads `arm` of a robot description; strict (unknown or missing keys are errors naming the
/// file, line and column). `description` is a path, or a robot name searched in
/// $CREASE_ROBOT_PATH, <exe>/../share/crease/robots, and the install prefix.
ArmModel load_arm(const std::string& description, const std::string& arm);
std::string find_robot_description(const std::string& name_or_path);

/// A parallel gripper: the one description planners (finger length) and judges (finger boxes)
/// read, from the robot. Closing along the endpoint frame's y axis; z is the approach.
struct GripperSpec {
  double finger_length_m = 0.1127;   // endpoint to jaw tips along the approach axis
  double pad_width_m = 0.02;         // along the sliding axis
  double finger_thickness_m = 0.01;  // along the closing axis
  double open_gap_m = 0.07;          // jaw gap while approaching
  double closed_gap_m = 0.006;       // jaw gap when closed on nothing
};
/// The `gripper:` section of a robot description (strict, like load_arm).
GripperSpec load_gripper(const std::string& description);

/// What a driver of a velocity-controlled arm provides: the interface crease's planners and
/// controllers use. A real Baxter driver implements it over ROS (joint_states in,
/// JointCommand VELOCITY_MODE out, the gripper action); SimulatedArm integrates in software.
class ArmDriver {
 public:
  virtual ~ArmDriver() = default;
  virtual const ArmModel& model() const = 0;
  virtual Vector joint_positions() const = 0;
  virtual Vector joint_velocities() const = 0;
  /// Commands joint velocities (rad/s) for the next control period; the driver enforces limits.
  virtual void send_joint_velocities(const Vector& qdot) = 0;
  virtual void set_gripper(bool closed) = 0;
  virtual bool gripper_closed() const = 0;
  /// Waits one control period (a real driver sleeps to its rate; the simulation integrates).
  virtual void wait_period() = 0;
  virtual double period_s() const = 0;
};

/// A simulated arm: integrates commanded velocities at a fixed rate, clamps them to the velocity
/// limits and stops each joint at its position limits (counting the times it had to).
class SimulatedArm final : public ArmDriver {
 public:
  SimulatedArm(ArmModel model, Vector q0, double rate_hz = 100.0);
  const ArmModel& model() const override { return model_; }
  Vector joint_positions() const override { return q_; }
  Vector joint_velocities() const override { return qdot_; }
  void send_joint_velocities(const Vector& qdot) override;
  void set_gripper(bool closed) override { closed_ = closed; }
  bool gripper_closed() const override { return closed_; }
  void wait_period() override;
  double period_s() const override { return dt_; }
  int velocity_clamps() const { return velocity_clamps_; }
  int limit_stops() const { return limit_stops_; }

 private:
  ArmModel model_;
  Vector q_, qdot_, command_;
  double dt_;
  bool closed_ = false;
  int velocity_clamps_ = 0, limit_stops_ = 0;
};

}  // namespace crease::robot
