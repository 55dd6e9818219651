#include <crease/error.hpp>
#include <crease/geometry.hpp>
#include <crease/ros1/conversions.hpp>

#include <sensor_msgs/point_cloud2_iterator.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace crease::ros1 {

namespace {
const sensor_msgs::PointField* find_field(const sensor_msgs::PointCloud2& msg, const std::string& name) {
  for (const auto& f : msg.fields)
    if (f.name == name) return &f;
  return nullptr;
}
std::size_t field_size(std::uint8_t datatype) {
  using F = sensor_msgs::PointField;
  switch (datatype) {
    case F::INT8: case F::UINT8: return 1;
    case F::INT16: case F::UINT16: return 2;
    case F::INT32: case F::UINT32: case F::FLOAT32: return 4;
    case F::FLOAT64: return 8;
    default: return 0;
  }
}
std::string fields_of(const sensor_msgs::PointCloud2& msg) {
  std::string s;
  for (const auto& f : msg.fields) s += (s.empty() ? "" : " ") + f.name;
  return s.empty() ? "none" : s;
}
}  // namespace

Cloud from_point_cloud2(const sensor_msgs::PointCloud2& msg, const std::string& origin) {
  using F = sensor_msgs::PointField;
  auto fail = [&](const std::string& why) { throw InputError("PointCloud2 from " + origin + ": " + why); };
  if (msg.is_bigendian) fail("big-endian clouds are not supported");
  if (msg.width == 0 || msg.height == 0) fail("empty cloud (" + std::to_string(msg.width) + " x " + std::to_string(msg.height) + ")");
  const std::uint64_t n = std::uint64_t(msg.width) * msg.height;
  if (msg.point_step == 0) fail("point_step is 0");
  if (std::uint64_t(msg.row_step) < std::uint64_t(msg.width) * msg.point_step)
    fail("row_step " + std::to_string(msg.row_step) + " is shorter than width x point_step");
  if (msg.data.size() < std::uint64_t(msg.row_step) * msg.height)
    fail("data holds " + std::to_string(msg.data.size()) + " bytes, the header says " +
         std::to_string(std::uint64_t(msg.row_step) * msg.height));
  // Every field used must lie inside a point and have the type read.
  auto check = [&](const char* name, std::initializer_list<std::uint8_t> types, bool required) -> const F* {
    const F* f = find_field(msg, name);
    if (!f) {
      if (required) fail(std::string("no '") + name + "' field (fields: " + fields_of(msg) + ")");
      return nullptr;
    }
    bool ok = false;
    for (auto t : types) ok |= f->datatype == t;
    if (!ok) fail(std::string("field '") + name + "' has datatype " + std::to_string(f->datatype) + ", not a type crease reads");
    if (f->count != 1) fail(std::string("field '") + name + "' has count " + std::to_string(f->count) + ", expected 1");
    if (f->offset + field_size(f->datatype) > msg.point_step)
      fail(std::string("field '") + name + "' lies outside the point (offset " + std::to_string(f->offset) + ", point_step " +
           std::to_string(msg.point_step) + ")");
    return f;
  };
  const F* fx = check("x", {F::FLOAT32}, true);
  const F* fy = check("y", {F::FLOAT32}, true);
  const F* fz = check("z", {F::FLOAT32}, true);
  const F* fnoise = check("noise", {F::FLOAT32}, false);
  const F* fintensity = check("intensity", {F::UINT16, F::FLOAT32}, false);
  const F* fgray = check("gray", {F::UINT8}, false);

  Cloud c;
  c.width = msg.width;
  c.height = msg.height;
  c.frame_id = msg.header.frame_id.empty() ? "sensor" : msg.header.frame_id;
  c.stamp_s = msg.header.stamp.toSec();
  c.origin = origin;
  c.points.resize(n);
  if (fnoise) c.noise.resize(n);
  if (fintensity) c.intensity.resize(n);
  if (fgray) c.gray.resize(n);
  auto read_f32 = [](const std::uint8_t* p) { float v; std::memcpy(&v, p, 4); return v; };
  for (std::uint32_t r = 0; r < msg.height; ++r)
    for (std::uint32_t col = 0; col < msg.width; ++col) {
      const std::size_t i = std::size_t(r) * msg.width + col;
      const std::uint8_t* p = msg.data.data() + std::size_t(r) * msg.row_step + std::size_t(col) * msg.point_step;
      Eigen::Vector3f q(read_f32(p + fx->offset), read_f32(p + fy->offset), read_f32(p + fz->offset));
      if (!q.allFinite()) q.setConstant(std::numeric_limits<float>::quiet_NaN());
      c.points[i] = q;
      if (fnoise) c.noise[i] = read_f32(p + fnoise->offset);
      if (fintensity) {
        if (fintensity->datatype == F::UINT16) {
          std::uint16_t v;
          std::memcpy(&v, p + fintensity->offset, 2);
          c.intensity[i] = v;
        } else {
          c.intensity[i] = read_f32(p + fintensity->offset);
        }
      }
      if (fgray) c.gray[i] = p[fgray->offset];
    }
  if (c.count_valid() == 0) fail("no finite point");
  return c;
}

sensor_msgs::PointCloud2 to_point_cloud2(const Cloud& cloud) {
  sensor_msgs::PointCloud2 msg;
  msg.header.frame_id = cloud.frame_id;
  msg.header.stamp = ros::Time(cloud.stamp_s > 0 ? cloud.stamp_s : 0.0);
  msg.height = cloud.height;
  msg.width = cloud.width;
  // The driver's layout: x y z noise (float32), intensity (uint16), gray (uint8); no padding.
  sensor_msgs::PointCloud2Modifier modifier(msg);
  modifier.setPointCloud2Fields(6, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32,
                                "z", 1, sensor_msgs::PointField::FLOAT32, "noise", 1, sensor_msgs::PointField::FLOAT32,
                                "intensity", 1, sensor_msgs::PointField::UINT16, "gray", 1, sensor_msgs::PointField::UINT8);
  modifier.resize(std::size_t(cloud.width) * cloud.height);
  msg.height = cloud.height;  // resize() makes the cloud unorganised; the driver's is organised
  msg.width = cloud.width;
  msg.row_step = msg.width * msg.point_step;
  msg.is_bigendian = false;
  msg.is_dense = false;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    std::uint8_t* p = msg.data.data() + i * msg.point_step;
    const Eigen::Vector3f& q = cloud.points[i];
    const float xyzn[4] = {q.x(), q.y(), q.z(), cloud.noise.empty() ? 0.f : cloud.noise[i]};
    std::memcpy(p, xyzn, sizeof xyzn);
    const float in = cloud.intensity.empty() ? 0.f : cloud.intensity[i];
    const std::uint16_t intensity = static_cast<std::uint16_t>(std::isfinite(in) ? std::clamp(in, 0.f, 65535.f) : 0.f);
    std::memcpy(p + 16, &intensity, 2);
    const float g = cloud.gray.empty() ? 0.f : cloud.gray[i];
    p[18] = static_cast<std::uint8_t>(std::isfinite(g) ? std::clamp(g, 0.f, 255.f) : 0.f);
  }
  return msg;
}

CameraModel from_camera_info(const sensor_msgs::CameraInfo& info, const std::string& name) {
  CameraModel m;
  m.name = name;
  m.frame_id = info.header.frame_id;
  m.width = static_cast<int>(info.width);
  m.height = static_cast<int>(info.height);
  m.fx = info.K[0];
  m.fy = info.K[4];
  m.cx = info.K[2];
  m.cy = info.K[5];
  m.distortion.assign(info.D.begin(), info.D.end());
  if (m.width <= 0 || m.height <= 0 || !(m.fx > 0) || !(m.fy > 0))
    throw InputError("camera_info of " + name + ": no image size or focal length");
  return m;
}

sensor_msgs::CameraInfo to_camera_info(const CameraModel& c) {
  sensor_msgs::CameraInfo info;
  info.header.frame_id = c.frame_id;
  info.width = static_cast<std::uint32_t>(c.width);
  info.height = static_cast<std::uint32_t>(c.height);
  info.distortion_model = "plumb_bob";
  info.D = c.distortion;
  info.K = {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {c.fx, 0, c.cx, 0, 0, c.fy, c.cy, 0, 0, 0, 1, 0};
  return info;
}

geometry_msgs::Pose to_pose(const GraspPose& g) {
  geometry_msgs::Pose p;
  p.position.x = g.position.x();
  p.position.y = g.position.y();
  p.position.z = g.position.z();
  const Eigen::Vector4d q = quaternion_xyzw(g.rotation);  // the same convention as result.json
  p.orientation.x = q[0];
  p.orientation.y = q[1];
  p.orientation.z = q[2];
  p.orientation.w = q[3];
  return p;
}

geometry_msgs::PoseStamped to_pose_stamped(const GraspPose& g, const std::string& frame_id, double stamp_s) {
  geometry_msgs::PoseStamped s;
  s.header.frame_id = frame_id;
  s.header.stamp = ros::Time(stamp_s > 0 ? stamp_s : 0.0);
  s.pose = to_pose(g);
  return s;
}

geometry_msgs::PoseArray to_pose_array(const PoseList& poses, const std::string& frame_id, double stamp_s) {
  geometry_msgs::PoseArray a;
  a.header.frame_id = frame_id;
  a.header.stamp = ros::Time(stamp_s > 0 ? stamp_s : 0.0);
  for (const auto& g : poses.poses) a.poses.push_back(to_pose(g));
  return a;
}

}  // namespace crease::ros1
