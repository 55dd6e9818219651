#include <crease/error.hpp>
#include <crease/hardware.hpp>

namespace crease {

Robot::~Robot() = default;

std::vector<ParamSpec> DescribedRobot::params(const Defaults& d) {
  return {param_text("description", d.description, {}, "robot description: a name under share/crease/robots or a path"),
          param_text("arm", d.arm, d.arms, "which arm"),
          param_real_list("observe_joints", d.observe_joints, "rad", -6.3, 6.3,
                          "arm configuration when a frame is taken (the observation pose); the controller starts here"),
          param_real_list("observe_door_joints", d.observe_door_joints, "rad", -6.3, 6.3,
                          "arm configuration when the washing machine's door is looked at (recovery); empty = observe_joints"),
          param_real_list("hand_eye", d.hand_eye, "m, rad", -3.2, 3.2,
                          "camera optical frame in the gripper endpoint frame: x y z roll pitch yaw (calibration)"),
          param_real("lift_height", d.lift_height_m, "m", 0.05, 2.0, d.lift_doc),
          param_real("rate", 100.0, "Hz", 1.0, 2000.0, "control rate of the simulated driver")};
}

void DescribedRobot::configure(const ParamValues& p) {
  arm_ = robot::load_arm(p.text("description"), p.text("arm"));
  gripper_ = robot::load_gripper(p.text("description"));
  auto joints = [&](const std::string& name, std::vector<double> q) {
    if (static_cast<int>(q.size()) != arm_.dof())
      throw Error(name + " has " + std::to_string(q.size()) + " values; " + arm_.robot + " " + arm_.arm + " has " +
                  std::to_string(arm_.dof()) + " joints");
    robot::Vector v = Eigen::Map<const robot::Vector>(q.data(), static_cast<Eigen::Index>(q.size()));
    for (int i = 0; i < arm_.dof(); ++i) {
      const auto& J = arm_.joints[static_cast<std::size_t>(i)];
      if (v[i] < J.lower || v[i] > J.upper)
        throw Error(name + "[" + std::to_string(i) + "] = " + std::to_string(v[i]) + " is outside " + J.name + "'s limits [" +
                    std::to_string(J.lower) + ", " + std::to_string(J.upper) + "]");
    }
    return v;
  };
  q_observe_ = joints("observe_joints", p.real_list("observe_joints"));
  const auto door = p.real_list("observe_door_joints");
  q_door_ = door.empty() ? q_observe_ : joints("observe_door_joints", door);
  const auto he = p.real_list("hand_eye");
  if (he.size() != 6) throw Error("hand_eye needs 6 values (x y z roll pitch yaw), got " + std::to_string(he.size()));
  hand_eye_ = robot::origin_xyz_rpy({he[0], he[1], he[2]}, {he[3], he[4], he[5]});
  lift_ = p.real("lift_height");
  rate_hz_ = p.real("rate");
}

std::unique_ptr<robot::ArmDriver> DescribedRobot::driver(const robot::Vector& q_start) const {
  return std::make_unique<robot::SimulatedArm>(arm_, q_start, rate_hz_);
}

}  // namespace crease
