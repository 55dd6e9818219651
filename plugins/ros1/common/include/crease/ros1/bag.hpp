#pragma once
// Writing PicoFlexx frames into a ROS 1 bag, as pico_flexx_driver records them: what `crease ros
// bag` and the ROS tests use to turn recordings (PCD/PLY) into bags.
#include <crease/hardware.hpp>
#include <crease/types.hpp>

#include <string>
#include <vector>

namespace crease::ros1 {

struct BagOptions {
  std::string topic = "/pico_flexx/points";
  std::string camera_info_topic = "/pico_flexx/camera_info";  // empty = no CameraInfo
  std::string frame_id = "pico_flexx_optical_frame";          // overrides the clouds' own
  double rate_hz = 5;   // stamps frame i at start + i / rate (the PicoFlexx's 5 fps default)
  double start_s = 1;   // the first stamp (ros::Time 0 is "no time" in ROS)
};

/// Writes one PointCloud2 (driver layout) per cloud and, with a camera, a CameraInfo with each.
/// Throws crease::Error naming the path when the bag cannot be written.
void write_bag(const std::string& path, const std::vector<Cloud>& clouds, const std::optional<CameraModel>& camera,
               const BagOptions& options);

/// The PicoFlexx's lens model as pico_flexx_driver reports it (docs/hardware.md): 224 x 171.
CameraModel picoflexx_camera();

}  // namespace crease::ros1
