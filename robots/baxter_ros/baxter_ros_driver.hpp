#pragma once
// An ArmDriver over the Baxter SDK's ROS 1 topics (RethinkRobotics baxter_interface):
//   in:  <ns>/joint_states (sensor_msgs/JointState, every joint of the robot, by name)
//   out: <ns>/limb/<arm>/joint_command (baxter_core_msgs/JointCommand, VELOCITY_MODE), every period
//        <ns>/end_effector/<arm>_gripper/command (baxter_core_msgs/EndEffectorCommand: grip, release)
// The Baxter drops back to holding position when commands stop for 0.2 s, so the controller's
// loop must keep publishing: wait_period() paces it on the steady clock.
#include <crease/robot/arm.hpp>

#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include <chrono>
#include <memory>
#include <mutex>
#include <string>

namespace crease::baxter_ros {

struct DriverOptions {
  std::string ns = "/robot";
  std::string arm = "right";
  double rate_hz = 100;
  double connect_timeout_s = 5;   // first joint state, command subscribers
  double state_timeout_s = 0.5;   // joint states older than this stop the arm (an error)
  double start_tolerance_rad = 0.05;
  unsigned gripper_id = 65538;    // the electric parallel gripper's hardware id
  double gripper_time_s = 0.6;    // the arm holds still this long after grip/release (the jaws move)
  // The arm keeps moving at the last velocity command this long when no new one comes (the Baxter
  // SDK's joint command timeout). The position limits must hold over it, not only over one period:
  // under load a command can come late.
  double command_hold_s = 0.2;
};

/// The topics of one arm: opened once by the robot and shared by the drivers it hands out, so
/// that a command published just before a driver goes away (the release) is still delivered and
/// each grasp does not wait for connections again.
class Connection {
 public:
  Connection(const robot::ArmModel& model, const DriverOptions& options);
  struct State {
    robot::Vector q, qdot;
    std::chrono::steady_clock::time_point time;
    bool valid = false;
  };
  State state() const;
  ros::Publisher command, gripper;
  std::string states_topic, command_topic, gripper_topic;

 private:
  void on_state(const sensor_msgs::JointStateConstPtr& msg);
  const robot::ArmModel& model_;
  mutable std::mutex mutex_;
  State state_;
  ros::Subscriber states_;  // last: unsubscribed first, before what its callback writes goes away
};

class Driver final : public robot::ArmDriver {
 public:
  /// Connects and checks that the arm is at `q_start` (the observation pose the frame was taken
  /// from); throws crease::Error naming the topic or the joint otherwise.
  Driver(robot::ArmModel model, const robot::Vector& q_start, DriverOptions options, std::shared_ptr<Connection> connection);
  ~Driver() override;  // commands zero velocity
  const robot::ArmModel& model() const override { return model_; }
  robot::Vector joint_positions() const override;
  robot::Vector joint_velocities() const override;
  void send_joint_velocities(const robot::Vector& qdot) override;
  void set_gripper(bool closed) override;
  bool gripper_closed() const override { return closed_; }
  void wait_period() override;
  double period_s() const override { return 1.0 / options_.rate_hz; }
  int velocity_clamps() const { return velocity_clamps_; }
  int limit_stops() const { return limit_stops_; }

 private:
  void publish(const robot::Vector& qdot);

  robot::ArmModel model_;
  DriverOptions options_;
  std::shared_ptr<Connection> connection_;
  std::chrono::steady_clock::time_point next_tick_;
  bool closed_ = false;
  unsigned sequence_ = 0;
  int velocity_clamps_ = 0, limit_stops_ = 0;
};

}  // namespace crease::baxter_ros
