#pragma once
// The process's one ROS 1 node. roscpp allows one ros::init per process, and several crease
// plugins (a live source, a publisher, the Baxter driver) may run in one pipeline, so they share
// the node this library starts on first use and keeps for the life of the process (plugin
// libraries stay loaded, so callbacks never outlive their code).
#include <ros/node_handle.h>

#include <string>

namespace crease::ros1 {

/// Starts the node on first call ("crease" plus a unique suffix, so several crease processes can
/// share one master) with a background spinner, and returns a handle. Throws crease::Error naming
/// the master URI when no master answers within `master_timeout_s` ("start roscore, or set
/// ROS_MASTER_URI").
ros::NodeHandle& node(double master_timeout_s = 5.0);

/// "5 s", "0.25 s": durations in messages.
std::string seconds(double s);

/// The master URI roscpp will use (ROS_MASTER_URI, default http://localhost:11311).
std::string master_uri();

}  // namespace crease::ros1
