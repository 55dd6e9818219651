#include <crease/perception/surface.hpp>

#include <pcl/features/integral_image_normal.h>
#include <pcl/point_types.h>

namespace crease::surface {

Estimate integral_image(const Cloud& c, int window_px, float max_depth_change_factor) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr pc(new pcl::PointCloud<pcl::PointXYZ>);
  pc->width = c.width;
  pc->height = c.height;
  pc->is_dense = false;
  pc->points.resize(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) pc->points[i].getVector3fMap() = c.points[i];
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
  ne.setMaxDepthChangeFactor(max_depth_change_factor);
  ne.setNormalSmoothingSize(static_cast<float>(std::max(2, window_px)));
  ne.setDepthDependentSmoothing(false);
  ne.setInputCloud(pc);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  Estimate e;
  e.normals.resize(c.size());
  e.curvature.resize(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto& n = normals.points[i];
    Eigen::Vector3f v(n.normal_x, n.normal_y, n.normal_z);
    if (!std::isfinite(v.x()) || !c.valid(i)) {
      e.normals[i].setConstant(std::numeric_limits<float>::quiet_NaN());
      e.curvature[i] = std::numeric_limits<float>::quiet_NaN();
      continue;
    }
    if (v.dot(c.points[i]) > 0) v = -v;  // face the camera at the origin
    e.normals[i] = v.normalized();
    e.curvature[i] = n.curvature;
  }
  return e;
}

}  // namespace crease::surface
