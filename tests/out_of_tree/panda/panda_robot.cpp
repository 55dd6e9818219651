// Robot `panda`: Franka Emika Panda with the Franka Hand and a wrist camera, written against
// crease's installed headers only. Unlike `baxter` it has no description file: the arm is
// built in code from the URDF's joint origins (franka_description, panda_arm.xacro), to show
// the whole crease::Robot interface.
#include <crease/error.hpp>
#include <crease/plugin.hpp>

#include <cmath>

namespace {
using crease::robot::origin_xyz_rpy;

crease::robot::ArmModel panda_arm() {
  crease::robot::ArmModel m;
  m.robot = "panda";
  m.arm = "arm";
  const double h = M_PI / 2;
  struct J { const char* name; double x, y, z, roll, lower, upper, velocity; };
  const J joints[] = {{"panda_joint1", 0, 0, 0.333, 0, -2.8973, 2.8973, 2.175},
                      {"panda_joint2", 0, 0, 0, -h, -1.7628, 1.7628, 2.175},
                      {"panda_joint3", 0, -0.316, 0, h, -2.8973, 2.8973, 2.175},
                      {"panda_joint4", 0.0825, 0, 0, h, -3.0718, -0.0698, 2.175},
                      {"panda_joint5", -0.0825, 0.384, 0, -h, -2.8973, 2.8973, 2.61},
                      {"panda_joint6", 0, 0, 0, h, -0.0175, 3.7525, 2.61},
                      {"panda_joint7", 0.088, 0, 0, h, -2.8973, 2.8973, 2.61}};
  for (const auto& j : joints) {
    crease::robot::Joint joint;
    joint.name = j.name;
    joint.origin = origin_xyz_rpy({j.x, j.y, j.z}, {j.roll, 0, 0});
    joint.lower = j.lower;
    joint.upper = j.upper;
    joint.max_velocity = j.velocity;
    m.joints.push_back(joint);
  }
  m.elbow_joint = 3;  // panda_joint4
  // Flange (0.107 along joint 7's z), then the hand, turned -45 deg: its fingers close along y.
  m.tool = origin_xyz_rpy({0, 0, 0.107}, {0, 0, -M_PI / 4});
  return m;
}
}  // namespace

class Panda final : public crease::Robot {
 public:
  static crease::PluginInfo info() {
    using namespace crease;
    return {"panda",
            PluginKind::robot,
            "Franka Emika Panda (7-DoF) with the Franka Hand and a wrist camera; simulated driver",
            {},
            {port<Transform>("camera_pose", "camera optical frame in the panda_link0 frame when the frame was taken")},
            // The "ready" pose: hand 0.59 m above the base's table, 0.31 m in front, pointing down.
            {param_real_list("observe_joints", {0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785}, "rad", -3.8, 3.8,
                             "arm configuration when a frame is taken"),
             param_real_list("hand_eye", {0.05, 0.0, 0.0, 0.0, 0.0, -1.5708}, "m, rad", -3.2, 3.2,
                             "camera optical frame in the hand frame: x y z roll pitch yaw"),
             param_real("lift_height", 0.3, "m", 0.05, 1.0, "bin task lift: the Panda's reach from its table is shorter than Baxter's"),
             param_real("rate", 100.0, "Hz", 1.0, 1000.0, "control rate of the simulated driver (libfranka itself runs at 1 kHz)")}};
  }
  void configure(const crease::ParamValues& p) override {
    arm_ = panda_arm();
    const auto q = p.real_list("observe_joints");
    if (q.size() != 7) throw crease::Error("panda: observe_joints needs 7 values");
    q_ = Eigen::Map<const crease::robot::Vector>(q.data(), 7);
    const auto he = p.real_list("hand_eye");
    if (he.size() != 6) throw crease::Error("panda: hand_eye needs 6 values");
    X_EC_ = origin_xyz_rpy({he[0], he[1], he[2]}, {he[3], he[4], he[5]});
    lift_ = p.real("lift_height");
    rate_ = p.real("rate");
    // Franka Hand: 0.1034 m from the hand frame to the finger tips' centre, 8 cm stroke.
    gripper_.finger_length_m = 0.1034;
    gripper_.pad_width_m = 0.018;
    gripper_.finger_thickness_m = 0.008;
    gripper_.open_gap_m = 0.08;
    gripper_.closed_gap_m = 0.004;
  }
  const crease::robot::ArmModel& arm() const override { return arm_; }
  const crease::robot::GripperSpec& gripper() const override { return gripper_; }
  Eigen::Isometry3d hand_eye() const override { return X_EC_; }
  crease::robot::Vector observation_joints() const override { return q_; }
  double lift_height_m() const override { return lift_; }
  std::unique_ptr<crease::robot::ArmDriver> driver(const crease::robot::Vector& q_start) const override {
    return std::make_unique<crease::robot::SimulatedArm>(arm_, q_start, rate_);
  }

 private:
  crease::robot::ArmModel arm_;
  crease::robot::GripperSpec gripper_;
  Eigen::Isometry3d X_EC_ = Eigen::Isometry3d::Identity();
  crease::robot::Vector q_;
  double lift_ = 0.3, rate_ = 100;
};

CREASE_PLUGIN(Panda)
