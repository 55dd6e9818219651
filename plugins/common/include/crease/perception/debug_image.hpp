#pragma once
// Debug pictures over the organised depth image. Every writer throws on failure.
#include <crease/geometry.hpp>
#include <crease/types.hpp>
#include <opencv2/core.hpp>
#include <string>

namespace crease::vis {

/// Grey depth image (near = bright), invalid pixels dark red; 3x upscaled for readability.
cv::Mat depth_image(const Cloud& cloud, int scale = 3);
/// A scalar field as a colour map (NaN = grey depth underneath); range [lo, hi] or auto if lo >= hi.
cv::Mat field_image(const Cloud& cloud, const std::vector<float>& values, float lo = 0, float hi = 0,
                    int scale = 3);
/// Marks masked pixels in a colour over the depth image.
cv::Mat mask_image(const Cloud& cloud, const std::vector<std::uint8_t>& mask, const cv::Scalar& colour,
                   int scale = 3);
/// Pixel (scaled) of a 3D point in the sensor frame, through the pinhole fitted to the cloud.
cv::Point to_pixel(const Pinhole& k, const Eigen::Vector3d& p, int scale = 3);
void draw_polyline(cv::Mat& img, const Pinhole& k, const std::vector<Eigen::Vector3d>& pts,
                   const cv::Scalar& colour, int scale = 3, bool closed = false, int thickness = 2);
/// Draws a grasp frame: closing red, sliding green, approach blue; `len` in metres.
void draw_frame(cv::Mat& img, const Pinhole& k, const GraspPose& g, double len, int scale = 3,
                int thickness = 2);
void save_png(const std::string& path, const cv::Mat& img);
/// Colour for index i (tab10 palette), for components, splines ...
cv::Scalar palette(int i);

}  // namespace crease::vis
