// Robot `baxter_ros`: the Baxter of robots/baxter (same description, observation poses, hand-eye,
// lift) driven over the Baxter SDK's ROS 1 topics instead of the simulated arm. The robot must
// be enabled (`rosrun baxter_tools enable_robot.py -e`) and at the observation pose when a
// pipeline executes a grasp; the driver checks the latter and refuses to move otherwise.
#include "baxter_defaults.hpp"
#include "baxter_ros_driver.hpp"

#include <crease/plugin.hpp>

class BaxterRos final : public crease::DescribedRobot {
 public:
  static crease::PluginInfo info() {
    using namespace crease;
    std::vector<ParamSpec> params = DescribedRobot::params(baxter::defaults());
    for (auto& p : params)
      if (p.name == "rate") p.doc = "control rate: joint velocity commands are published this often (the Baxter needs at least 5 Hz)";
    params.push_back(param_text("namespace", std::string("/robot"), {}, "the Baxter SDK's topic namespace"));
    params.push_back(param_real("connect_timeout", 5.0, "s", 0.1, 600.0,
                                "how long to wait for the master, the first joint state and the command topics' subscribers"));
    params.push_back(param_real("state_timeout", 0.5, "s", 0.01, 10.0,
                                "joint states older than this while moving stop the arm with an error"));
    params.push_back(param_real("start_tolerance", 0.05, "rad", 0.0, 1.0,
                                "how far each joint may be from the observation pose when execution starts"));
    params.push_back(param_real("gripper_time", 0.6, "s", 0.0, 10.0,
                                "after grip or release the arm holds still this long while the jaws move"));
    params.push_back(param_int("gripper_id", 65538, 0, 4294967295.0, "the gripper's hardware id in EndEffectorCommand (65538: electric parallel gripper)"));
    return {"baxter_ros",
            PluginKind::robot,
            "Rethink Baxter over ROS 1: joint_states in, JointCommand VELOCITY_MODE and EndEffectorCommand out (Baxter SDK topics)",
            {},
            {port<Transform>("camera_pose", "camera optical frame in the robot base frame when the frame was taken (written by the runtime)")},
            params};
  }
  void configure(const crease::ParamValues& p) override {
    DescribedRobot::configure(p);
    options_.ns = p.text("namespace");
    options_.arm = p.text("arm");
    options_.rate_hz = p.real("rate");
    options_.connect_timeout_s = p.real("connect_timeout");
    options_.state_timeout_s = p.real("state_timeout");
    options_.start_tolerance_rad = p.real("start_tolerance");
    options_.gripper_id = static_cast<unsigned>(p.integer("gripper_id"));
    options_.gripper_time_s = p.real("gripper_time");
  }
  std::unique_ptr<crease::robot::ArmDriver> driver(const crease::robot::Vector& q_start) const override {
    // The topics are opened on the first grasp (a pipeline that never executes needs no robot
    // on line) and kept for the robot's life.
    if (!connection_) connection_ = std::make_shared<crease::baxter_ros::Connection>(arm(), options_);
    return std::make_unique<crease::baxter_ros::Driver>(arm(), q_start, options_, connection_);
  }

 private:
  crease::baxter_ros::DriverOptions options_;
  mutable std::shared_ptr<crease::baxter_ros::Connection> connection_;
};

CREASE_PLUGIN(BaxterRos)
