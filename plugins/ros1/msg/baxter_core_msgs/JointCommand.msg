# baxter_core_msgs/JointCommand (Baxter SDK, RethinkRobotics/baxter_common): the arm command.
# Written here because Debian does not package baxter_core_msgs; gencpp turns it into the C++
# header at build time, and a test checks its MD5 against the SDK's (19bfec84...).
int32 mode
float64[] command
string[]  names

int32 POSITION_MODE=1
int32 VELOCITY_MODE=2
int32 TORQUE_MODE=3
int32 RAW_POSITION_MODE=4
