// Robot `baxter`: Rethink Baxter, one arm (right by default) with the electric parallel gripper
// and the PicoFlexx on the wrist. Kinematics and gripper from robots/baxter/baxter.yaml; the
// driver is the simulated arm (the ROS driver speaks the Baxter SDK topics instead).
#include "baxter_defaults.hpp"

#include <crease/plugin.hpp>

class Baxter final : public crease::DescribedRobot {
 public:
  static crease::PluginInfo info() {
    using namespace crease;
    const Defaults d = baxter::defaults();
    return {"baxter",
            PluginKind::robot,
            "Rethink Baxter: 7-DoF arm, electric parallel gripper, eye-in-hand camera; simulated driver at `rate`",
            {},
            {port<Transform>("camera_pose", "camera optical frame in the robot base frame when the frame was taken (written by the runtime)")},
            DescribedRobot::params(d)};
  }
};

CREASE_PLUGIN(Baxter)
