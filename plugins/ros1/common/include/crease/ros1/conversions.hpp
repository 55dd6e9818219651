#pragma once
// crease types <-> ROS 1 messages.
#include <crease/hardware.hpp>
#include <crease/types.hpp>

#include <geometry_msgs/PoseArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/PointCloud2.h>

#include <string>

namespace crease::ros1 {

/// A PointCloud2 as pico_flexx_driver publishes it (`/pico_flexx/points`: organised 224 x 171,
/// float32 x y z noise, uint16 intensity, uint8 gray, invalid points NaN) or any cloud with
/// float32 x y z; noise, intensity and gray are read when present (intensity as uint16 or
/// float32). Throws InputError naming `origin` and the problem for anything else (a missing or
/// mistyped field, a big-endian cloud, data shorter than its header says, no finite point).
Cloud from_point_cloud2(const sensor_msgs::PointCloud2& msg, const std::string& origin);

/// The cloud in pico_flexx_driver's layout (point step 19; noise, intensity, gray written as 0
/// when the cloud has none), stamped with the cloud's stamp and frame id.
sensor_msgs::PointCloud2 to_point_cloud2(const Cloud& cloud);

/// The camera model of a CameraInfo (plumb_bob distortion or none).
CameraModel from_camera_info(const sensor_msgs::CameraInfo& info, const std::string& name);
sensor_msgs::CameraInfo to_camera_info(const CameraModel& camera);

geometry_msgs::Pose to_pose(const GraspPose& grasp);
geometry_msgs::PoseStamped to_pose_stamped(const GraspPose& grasp, const std::string& frame_id, double stamp_s);
geometry_msgs::PoseArray to_pose_array(const PoseList& poses, const std::string& frame_id, double stamp_s);

}  // namespace crease::ros1
