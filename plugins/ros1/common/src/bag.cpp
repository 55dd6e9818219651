#include <crease/error.hpp>
#include <crease/picoflexx/sensor.hpp>
#include <crease/ros1/bag.hpp>
#include <crease/ros1/conversions.hpp>

#include <rosbag/bag.h>

namespace crease::ros1 {

CameraModel picoflexx_camera() {
  const picoflexx::Intrinsics lens;  // the simulated sensor's lens: one model in crease
  CameraModel c;
  c.name = "pmd PicoFlexx";
  c.frame_id = "pico_flexx_optical_frame";
  c.width = lens.width, c.height = lens.height;
  c.fx = lens.fx, c.fy = lens.fy, c.cx = lens.cx, c.cy = lens.cy;
  c.distortion = {lens.k1, lens.k2, lens.p1, lens.p2, lens.k3};
  c.min_range_m = 0.1, c.max_range_m = 4.0;
  c.frame_rate_hz = 5;
  return c;
}

void write_bag(const std::string& path, const std::vector<Cloud>& clouds, const std::optional<CameraModel>& camera,
               const BagOptions& o) {
  if (clouds.empty()) throw Error("write_bag: no frame to write into '" + path + "'");
  if (!(o.rate_hz > 0)) throw Error("write_bag: rate must be positive");
  try {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    for (std::size_t i = 0; i < clouds.size(); ++i) {
      Cloud c = clouds[i];
      c.check();
      if (!o.frame_id.empty()) c.frame_id = o.frame_id;
      c.stamp_s = o.start_s + double(i) / o.rate_hz;
      sensor_msgs::PointCloud2 msg = to_point_cloud2(c);
      msg.header.seq = static_cast<std::uint32_t>(i);
      const ros::Time t(c.stamp_s);
      if (camera && !o.camera_info_topic.empty()) {
        sensor_msgs::CameraInfo info = to_camera_info(*camera);
        info.header = msg.header;
        bag.write(o.camera_info_topic, t, info);
      }
      bag.write(o.topic, t, msg);
    }
    bag.close();
  } catch (const rosbag::BagException& e) {
    throw Error("cannot write bag '" + path + "': " + e.what());
  }
}

}  // namespace crease::ros1
