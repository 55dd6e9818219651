#include <crease/error.hpp>
#include <crease/perception/debug_image.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace crease::vis {

namespace {
cv::Mat grey_depth(const Cloud& c) {
  float lo = 1e9f, hi = -1e9f;
  for (const auto& p : c.points)
    if (std::isfinite(p.z())) lo = std::min(lo, p.z()), hi = std::max(hi, p.z());
  cv::Mat img(static_cast<int>(c.height), static_cast<int>(c.width), CV_8UC3);
  for (std::uint32_t i = 0; i < c.size(); ++i) {
    float z = c.points[i].z();
    cv::Vec3b v(0, 0, 90);
    if (std::isfinite(z)) {
      auto g = static_cast<uchar>(40 + 200 * (hi - z) / std::max(1e-6f, hi - lo));
      v = cv::Vec3b(g, g, g);
    }
    img.at<cv::Vec3b>(static_cast<int>(i / c.width), static_cast<int>(i % c.width)) = v;
  }
  return img;
}
cv::Mat upscale(const cv::Mat& m, int s) {
  cv::Mat out;
  cv::resize(m, out, cv::Size(), s, s, cv::INTER_NEAREST);
  return out;
}
}  // namespace

cv::Mat depth_image(const Cloud& cloud, int scale) {
  if (!cloud.organized()) throw Error("depth_image needs an organised cloud");
  return upscale(grey_depth(cloud), scale);
}

cv::Mat field_image(const Cloud& c, const std::vector<float>& values, float lo, float hi, int scale) {
  if (!c.organized()) throw Error("field_image needs an organised cloud");
  if (lo >= hi) {
    lo = 1e30f;
    hi = -1e30f;
    for (float v : values)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    if (lo >= hi) hi = lo + 1;
  }
  cv::Mat base = grey_depth(c), idx(base.size(), CV_8U, cv::Scalar(0)), col;
  for (std::uint32_t i = 0; i < c.size(); ++i)
    if (std::isfinite(values[i]))
      idx.at<uchar>(static_cast<int>(i / c.width), static_cast<int>(i % c.width)) =
          static_cast<uchar>(std::clamp(255.f * (values[i] - lo) / (hi - lo), 0.f, 255.f));
  cv::applyColorMap(idx, col, cv::COLORMAP_TURBO);
  for (std::uint32_t i = 0; i < c.size(); ++i)
    if (std::isfinite(values[i]))
      base.at<cv::Vec3b>(static_cast<int>(i / c.width), static_cast<int>(i % c.width)) =
          col.at<cv::Vec3b>(static_cast<int>(i / c.width), static_cast<int>(i % c.width));
  return upscale(base, scale);
}

cv::Mat mask_image(const Cloud& c, const std::vector<std::uint8_t>& mask, const cv::Scalar& colour, int scale) {
  cv::Mat base = grey_depth(c);
  for (std::uint32_t i = 0; i < c.size() && i < mask.size(); ++i)
    if (mask[i]) {
      auto& px = base.at<cv::Vec3b>(static_cast<int>(i / c.width), static_cast<int>(i % c.width));
      for (int k = 0; k < 3; ++k) px[k] = static_cast<uchar>(0.4 * px[k] + 0.6 * colour[k]);
    }
  return upscale(base, scale);
}

cv::Point to_pixel(const Pinhole& k, const Eigen::Vector3d& p, int scale) {
  Eigen::Vector2d uv = k.project(p);
  return {static_cast<int>(std::lround(uv.x() * scale)), static_cast<int>(std::lround(uv.y() * scale))};
}

void draw_polyline(cv::Mat& img, const Pinhole& k, const std::vector<Eigen::Vector3d>& pts, const cv::Scalar& colour,
                   int scale, bool closed, int thickness) {
  std::vector<cv::Point> px;
  for (const auto& p : pts) px.push_back(to_pixel(k, p, scale));
  if (px.size() >= 2) cv::polylines(img, px, closed, colour, thickness, cv::LINE_AA);
}

void draw_frame(cv::Mat& img, const Pinhole& k, const GraspPose& g, double len, int scale, int thickness) {
  const cv::Scalar cols[3] = {{0, 0, 255}, {0, 200, 0}, {255, 80, 0}};
  cv::Point o = to_pixel(k, g.position, scale);
  for (int a = 0; a < 3; ++a) {
    // The approach axis points away from the camera; draw it shorter so it stays readable.
    double l = a == 2 ? len * 0.5 : len;
    cv::arrowedLine(img, o, to_pixel(k, g.position + l * g.rotation.col(a), scale), cols[a], thickness, cv::LINE_AA, 0, 0.2);
  }
  cv::circle(img, o, thickness + 1, {255, 255, 255}, cv::FILLED, cv::LINE_AA);
}

void save_png(const std::string& path, const cv::Mat& img) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception& e) {
    throw Error("cannot write " + path + ": " + e.what());
  }
  if (!ok) throw Error("cannot write " + path);
}

cv::Scalar palette(int i) {
  static const cv::Scalar p[10] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214}, {189, 103, 148},
                                   {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23}};
  return p[((i % 10) + 10) % 10];
}

}  // namespace crease::vis
