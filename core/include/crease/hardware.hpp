#pragma once
// The hardware a pipeline runs with: a robot plugin (kind `robot`: arm model, gripper, driver,
// hand-eye transform, observation pose) and a sensor plugin (kind `sensor`: a source of frames
// that also describes its camera). A descriptor names them under `robot:` and `sensor:`; the
// runtime creates them once and hands them to every stage (Stage::connect) before configure.
#include <boost/config.hpp>
#include <crease/params.hpp>
#include <crease/robot/arm.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace crease {

/// A depth camera's model: what a sensor plugin tells the stages about its frames.
struct CameraModel {
  std::string name;              // "pmd PicoFlexx"
  std::string frame_id;          // the optical frame's name (ROS: x right, y down, z forward)
  int width = 0, height = 0;     // pixels
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::vector<double> distortion;  // Brown-Conrady k1 k2 p1 p2 k3
  double min_range_m = 0, max_range_m = 0;
  double frame_rate_hz = 0;
};

/// A robot: one arm with its gripper and its eye-in-hand camera mount.
class BOOST_SYMBOL_VISIBLE Robot {
 public:
  virtual ~Robot();
  /// Called once, with checked parameter values, before any stage is configured.
  virtual void configure(const ParamValues& params) = 0;
  virtual const robot::ArmModel& arm() const = 0;
  virtual const robot::GripperSpec& gripper() const = 0;
  /// The camera's optical frame in the gripper endpoint frame (hand-eye calibration).
  virtual Eigen::Isometry3d hand_eye() const = 0;
  /// The arm's configuration when a frame is taken (the observation pose, over the bin).
  virtual robot::Vector observation_joints() const = 0;
  /// The observation pose in front of the washing machine's door (the recovery task); a robot
  /// with no such pose looks from its one observation pose.
  virtual robot::Vector door_observation_joints() const { return observation_joints(); }
  /// How far the bin task lifts a grasped cloth: what the arm can reach from its bin grasps.
  virtual double lift_height_m() const = 0;
  /// A driver for the arm. A simulated robot starts it at `q_start`; a real one connects to the
  /// arm, which must then be at `q_start` (the driver checks and says so).
  virtual std::unique_ptr<robot::ArmDriver> driver(const robot::Vector& q_start) const = 0;
  /// The camera pose in the robot's base frame at the observation pose.
  Eigen::Isometry3d camera_in_base() const { return arm().forward(observation_joints()) * hand_eye(); }
};

/// What the runtime hands to each stage: null / empty when the descriptor names none.
struct Hardware {
  const Robot* robot = nullptr;
  std::optional<CameraModel> camera;
};

/// The common robot: an arm and gripper from a robot description file
/// (robots/<name>/<name>.yaml), the observation pose, hand-eye and lift as parameters, and a
/// simulated driver. A plugin for another arm with a description file derives from it and
/// gives its own defaults (robots/baxter/baxter_robot.cpp); one with no file implements Robot.
class BOOST_SYMBOL_VISIBLE DescribedRobot : public Robot {
 public:
  struct Defaults {
    std::string description;  // robot name or path
    std::string arm;
    std::vector<std::string> arms;  // allowed arm names
    std::vector<double> observe_joints;
    std::vector<double> observe_door_joints;  // empty: the same as observe_joints
    std::vector<double> hand_eye;  // x y z roll pitch yaw
    double lift_height_m = 0.6;
    std::string lift_doc;  // why this lift
  };
  /// The parameters every described robot declares, with these defaults.
  static std::vector<ParamSpec> params(const Defaults& d);
  void configure(const ParamValues& params) override;
  const robot::ArmModel& arm() const override { return arm_; }
  const robot::GripperSpec& gripper() const override { return gripper_; }
  Eigen::Isometry3d hand_eye() const override { return hand_eye_; }
  robot::Vector observation_joints() const override { return q_observe_; }
  robot::Vector door_observation_joints() const override { return q_door_; }
  double lift_height_m() const override { return lift_; }
  /// A SimulatedArm at `rate_hz` (parameter `rate`).
  std::unique_ptr<robot::ArmDriver> driver(const robot::Vector& q_start) const override;

 private:
  robot::ArmModel arm_;
  robot::GripperSpec gripper_;
  Eigen::Isometry3d hand_eye_ = Eigen::Isometry3d::Identity();
  robot::Vector q_observe_, q_door_;
  double lift_ = 0.6, rate_hz_ = 100;
};

}  // namespace crease
