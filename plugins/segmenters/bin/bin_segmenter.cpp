// Segmenter `bin`: finds a rectangular bin in an organised cloud (any yaw, partly visible,
// camera not level), keeps the points inside it, fits the bin-floor reference plane and gives
// every kept point its height above the floor.
//
// 1. Dominant plane (PCL RANSAC) = the ground or the bin floor: it gives "up".
// 2. Occluding depth edges (range jump > edge_jump to a neighbour) that stand high above that
//    plane vote for the rim height (histogram mode).
// 3. Rim = the largest 8-connected image component of points at rim height; a rotated rectangle
//    (OpenCV minAreaRect) in the plane's coordinates gives the bin's top contour and yaw.
// 4. Checks that it is a bin: sides within range, rim points lie along the rectangle border
//    (a ring, not a blob), the inside lies lower than the rim.
// 5. Floor: plane through the lowest interior points (least squares on points near the low
//    percentile), parallel fallback when the cloth hides the floor.
#include <crease/perception/debug_image.hpp>
#include <crease/plugin.hpp>

#include <Eigen/Eigenvalues>

#include <opencv2/imgproc.hpp>
#include <pcl/ModelCoefficients.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

using namespace crease;

namespace {

Plane ransac_plane(const Cloud& c, double threshold, int stride) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr pts(new pcl::PointCloud<pcl::PointXYZ>);
  for (std::uint32_t r = 0; r < c.height; r += stride)
    for (std::uint32_t k = 0; k < c.width; k += stride) {
      const auto& p = c.points[r * c.width + k];
      if (std::isfinite(p.z())) pts->push_back({p.x(), p.y(), p.z()});
    }
  if (pts->size() < 100) throw InputError("too few valid points (" + std::to_string(pts->size()) + ") to find a plane");
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(threshold);
  seg.setMaxIterations(200);
  seg.setInputCloud(pts);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coef;
  seg.segment(inliers, coef);
  if (coef.values.size() != 4) throw InputError("no dominant plane found");
  Plane pl;
  pl.normal = Eigen::Vector3d(coef.values[0], coef.values[1], coef.values[2]);
  double n = pl.normal.norm();
  pl.normal /= n;
  pl.offset = coef.values[3] / n;
  if (pl.offset < 0) {  // camera (origin) on the positive side: the normal points up, toward it
    pl.normal = -pl.normal;
    pl.offset = -pl.offset;
  }
  return pl;
}

// Least-squares plane through points, oriented like `like`.
bool fit_plane(const std::vector<Eigen::Vector3d>& pts, const Plane& like, Plane& out) {
  if (pts.size() < 30) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d n = es.eigenvectors().col(0);
  if (n.dot(like.normal) < 0) n = -n;
  if (n.dot(like.normal) < std::cos(0.26)) return false;  // > 15 deg off "up": not the floor
  out.normal = n;
  out.offset = -n.dot(mean);
  return true;
}

}  // namespace

class BinSegmenter final : public Stage {
 public:
  static PluginInfo info() {
    return {"bin",
            PluginKind::segmenter,
            "Finds the bin (rim ring -> rotated rectangle), keeps the points inside it and fits the bin-floor plane",
            {port<Cloud>("cloud", "organised scene cloud")},
            {port<PointMask>("inside", "points inside the bin (margin from the walls, below the rim)"),
             port<Plane>("plane", "bin-floor reference plane, normal pointing up (into the bin, toward the camera)"),
             port<Polygon>("contour", "the bin's top contour (rim rectangle corners)"),
             port<ScalarField>("height", "height of every kept point above the floor (m); NaN elsewhere"),
             port<PointMask>("cloth", "kept points at least min_cloth_height above the floor")},
            {param_real("edge_jump", 0.02, "m", 0.005, 0.2, "range jump between neighbour pixels that marks a depth discontinuity (method: ~2 cm)"),
             param_real("plane_threshold", 0.01, "m", 0.001, 0.05, "RANSAC inlier distance for the dominant plane"),
             param_real("min_bin_height", 0.04, "m", 0.01, 1.0, "lowest rim height above the dominant plane"),
             param_real("max_bin_height", 0.30, "m", 0.05, 2.0, "highest rim height above the dominant plane (method: 0.3 m)"),
             param_real("rim_tolerance", 0.015, "m", 0.002, 0.1, "half-width of the rim height band"),
             param_int("rim_gap_px", 2, 0, 10, "rim gaps up to this many pixels are closed before labelling the ring"),
             param_real("min_side", 0.20, "m", 0.05, 3.0, "shortest accepted bin side"),
             param_real("max_side", 1.20, "m", 0.1, 5.0, "longest accepted bin side"),
             param_real("ring_band", 0.04, "m", 0.005, 0.2, "rim points must lie this close to the rectangle border"),
             param_real("min_ring_fraction", 0.8, "", 0.1, 1.0, "fraction of rim points that must lie in the band (a ring, not a blob)"),
             param_real("wall_margin", 0.05, "m", 0.0, 0.3, "padding from the rim's outer edge to the kept interior (method: 5 cm)"),
             param_real("rim_clearance", 0.01, "m", 0.0, 0.1, "kept points lie at least this far below the rim"),
             param_real("floor_percentile", 0.02, "", 0.0, 0.5, "interior height percentile taken as the floor level"),
             param_real("floor_band", 0.012, "m", 0.002, 0.05, "interior points this close to the floor level fit the floor plane"),
             param_real("min_cloth_height", 0.03, "m", 0.0, 0.3, "cloth must rise this far above the floor to be worth grasping (method: 3 cm)"),
             param_int("min_cloth_points", 150, 1, std::nullopt, "fewer cloth points than this = empty bin")}};
  }

  void configure(const ParamValues& p) override {
    p_ = p;
    if (p.real("min_side") >= p.real("max_side")) throw Error("min_side must be smaller than max_side");
    if (p.real("min_bin_height") >= p.real("max_bin_height")) throw Error("min_bin_height must be smaller than max_bin_height");
  }

  void process(StageContext& ctx) override {
    const Cloud& c = ctx.input<Cloud>("cloud");
    if (!c.organized()) throw InputError("the bin segmenter needs an organised cloud (got " + std::to_string(c.width) + " x " + std::to_string(c.height) + ")");
    const int W = static_cast<int>(c.width), H = static_cast<int>(c.height);
    const std::size_t n = c.size();
    const float nan = std::numeric_limits<float>::quiet_NaN();

    Plane ground = ransac_plane(c, p_.real("plane_threshold"), 2);
    std::vector<float> h(n, nan);
    for (std::size_t i = 0; i < n; ++i)
      if (c.valid(i)) h[i] = static_cast<float>(ground.signed_distance(c.points[i].cast<double>()));

    // Near side of occluding edges, high above the dominant plane, vote for the rim height.
    const double jump = p_.real("edge_jump"), hmin = p_.real("min_bin_height"), hmax = p_.real("max_bin_height");
    const double bin_w = 0.005;
    std::vector<int> hist(static_cast<std::size_t>(hmax / bin_w) + 2, 0);
    for (int r = 1; r + 1 < H; ++r)
      for (int k = 1; k + 1 < W; ++k) {
        std::size_t i = static_cast<std::size_t>(r) * W + k;
        if (!std::isfinite(h[i]) || h[i] < hmin || h[i] > hmax) continue;
        float ri = c.points[i].norm();
        bool edge = false;
        for (std::size_t j : {i - 1, i + 1, i - W, i + W})
          edge |= !c.valid(j) || c.points[j].norm() - ri > jump;
        if (edge) ++hist[static_cast<std::size_t>(h[i] / bin_w)];
      }
    int best = -1, best_count = 0;
    for (std::size_t b = 1; b + 1 < hist.size(); ++b) {
      int s = hist[b - 1] + hist[b] + hist[b + 1];
      if (s > best_count) best_count = s, best = static_cast<int>(b);
    }
    cv::Mat rim_mask(H, W, CV_8U, cv::Scalar(0));
    const int gap_px = static_cast<int>(p_.integer("rim_gap_px"));
    auto no_bin = [&](const std::string& why) {
      if (ctx.debug()) {
        std::vector<std::uint8_t> m(n, 0);
        for (std::size_t i = 0; i < n; ++i) m[i] = rim_mask.at<uchar>(static_cast<int>(i / W), static_cast<int>(i % W)) != 0;
        vis::save_png(ctx.debug_path("segmentation.png"), vis::mask_image(c, m, {40, 40, 230}));
      }
      ctx.end_frame("no_bin", "no bin found: " + why);
    };
    if (best < 0 || best_count < 50) return no_bin("no rim-like depth edges high above the dominant plane");
    double rim_sum = 0;
    int rim_n = 0;
    for (int b = best - 1; b <= best + 1; ++b) rim_sum += hist[b] * (b + 0.5) * bin_w, rim_n += hist[b];
    const double h_rim = rim_sum / rim_n;

    // Rim ring = largest connected image component of points at rim height.
    const double tol = p_.real("rim_tolerance");
    for (std::size_t i = 0; i < n; ++i)
      if (std::isfinite(h[i]) && std::abs(h[i] - h_rim) < tol) rim_mask.at<uchar>(static_cast<int>(i / W), static_cast<int>(i % W)) = 255;
    // The rim is a thin band in the image, broken at corners and by flying pixels: close small
    // gaps before labelling, then keep only true rim pixels of the chosen component.
    cv::Mat closed, labels, stats, centroids;
    cv::dilate(rim_mask, closed, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * gap_px + 1, 2 * gap_px + 1}));
    int nl = cv::connectedComponentsWithStats(closed, labels, stats, centroids, 8, CV_32S);
    // Components at rim height, largest first; the ring may be broken into several pieces
    // (corners, occlusion by cloth), so pieces are merged greedily while the union still looks
    // like a ring of plausible size.
    std::vector<int> order;
    for (int l = 1; l < nl; ++l)
      if (stats.at<int>(l, cv::CC_STAT_AREA) >= 30) order.push_back(l);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return stats.at<int>(a, cv::CC_STAT_AREA) > stats.at<int>(b, cv::CC_STAT_AREA); });
    if (order.empty()) return no_bin("no connected rim at height " + std::to_string(h_rim) + " m");

    Eigen::Vector3d u, v;
    ground.basis(u, v);
    std::vector<std::vector<cv::Point2f>> pieces(nl);
    for (std::size_t i = 0; i < n; ++i) {
      int r = static_cast<int>(i / W), k = static_cast<int>(i % W);
      if (!rim_mask.at<uchar>(r, k)) continue;
      Eigen::Vector3d q = c.points[i].cast<double>();
      pieces[labels.at<int>(r, k)].emplace_back(static_cast<float>(q.dot(u)), static_cast<float>(q.dot(v)));
    }
    const double band = p_.real("ring_band");
    struct RectFit {
      cv::RotatedRect rect;
      double ring_fraction = 0, long_side = 0, short_side = 0;
    };
    auto fit = [&](const std::vector<cv::Point2f>& pts) {
      RectFit f;
      f.rect = cv::minAreaRect(pts);
      f.long_side = std::max(f.rect.size.width, f.rect.size.height);
      f.short_side = std::min(f.rect.size.width, f.rect.size.height);
      const double ca = std::cos(f.rect.angle * M_PI / 180.0), sa = std::sin(f.rect.angle * M_PI / 180.0);
      const double hw = 0.5 * f.rect.size.width, hh = 0.5 * f.rect.size.height;
      int on = 0;
      for (const auto& q : pts) {
        double dx = q.x - f.rect.center.x, dy = q.y - f.rect.center.y;
        double rx = ca * dx + sa * dy, ry = -sa * dx + ca * dy;
        on += std::min(hw - std::abs(rx), hh - std::abs(ry)) < band;
      }
      f.ring_fraction = static_cast<double>(on) / std::max<std::size_t>(1, pts.size());
      return f;
    };
    auto plausible = [&](const RectFit& f) {
      return f.ring_fraction >= p_.real("min_ring_fraction") && f.long_side <= p_.real("max_side");
    };
    std::vector<cv::Point2f> rim2d = pieces[order[0]];
    RectFit best_fit = fit(rim2d);
    for (std::size_t k = 1; k < order.size(); ++k) {
      std::vector<cv::Point2f> merged = rim2d;
      merged.insert(merged.end(), pieces[order[k]].begin(), pieces[order[k]].end());
      RectFit f = fit(merged);
      if (plausible(f) && f.short_side >= best_fit.short_side - 1e-3) {
        rim2d = std::move(merged);
        best_fit = f;
      }
    }
    const cv::RotatedRect rect = best_fit.rect;
    if (best_fit.short_side < p_.real("min_side") || best_fit.long_side > p_.real("max_side"))
      return no_bin("rim rectangle " + std::to_string(best_fit.long_side) + " x " + std::to_string(best_fit.short_side) +
                    " m is outside the accepted sizes");
    if (best_fit.ring_fraction < p_.real("min_ring_fraction"))
      return no_bin("points at rim height form a blob, not a ring (" + std::to_string(int(100 * best_fit.ring_fraction)) +
                    "% on the border)");
    const double ca = std::cos(rect.angle * M_PI / 180.0), sa = std::sin(rect.angle * M_PI / 180.0);
    auto to_rect = [&](double x, double y) {  // coordinates in the rectangle's own axes
      double dx = x - rect.center.x, dy = y - rect.center.y;
      return Eigen::Vector2d(ca * dx + sa * dy, -sa * dx + ca * dy);
    };
    const double hw = 0.5 * rect.size.width, hh = 0.5 * rect.size.height;

    // Interior: inside the rectangle shrunk by the wall margin, below the rim.
    const double margin = p_.real("wall_margin");
    const double clearance = p_.real("rim_clearance");
    std::vector<std::size_t> interior;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(h[i]) || h[i] > h_rim - tol - clearance) continue;
      Eigen::Vector3d q = c.points[i].cast<double>();
      Eigen::Vector2d r = to_rect(q.dot(u), q.dot(v));
      if (std::abs(r.x()) < hw - margin && std::abs(r.y()) < hh - margin) interior.push_back(i);
    }
    if (interior.size() < 100) return no_bin("the rim encloses almost no visible points");
    std::vector<float> hi;
    for (auto i : interior) hi.push_back(h[i]);
    std::sort(hi.begin(), hi.end());
    const double floor_level = hi[static_cast<std::size_t>(p_.real("floor_percentile") * (hi.size() - 1))];
    if (h_rim - floor_level < hmin) return no_bin("the inside is not lower than the rim (" + std::to_string(h_rim - floor_level) + " m)");
    std::vector<Eigen::Vector3d> floor_pts;
    for (auto i : interior)
      if (std::abs(h[i] - floor_level) < p_.real("floor_band")) floor_pts.push_back(c.points[i].cast<double>());
    Plane floor = ground;
    floor.offset = ground.offset - floor_level;  // parallel fallback
    Plane fitted;
    if (floor_pts.size() > 200 && fit_plane(floor_pts, ground, fitted)) floor = fitted;

    // Outputs.
    PointMask inside, cloth;
    inside.values.assign(n, 0);
    cloth.values.assign(n, 0);
    ScalarField height;
    height.unit = "m";
    height.values.assign(n, nan);
    const double min_cloth = p_.real("min_cloth_height");
    std::size_t cloth_count = 0;
    for (auto i : interior) {
      double hf = floor.signed_distance(c.points[i].cast<double>());
      if (hf < -0.02) continue;  // below the floor: noise or flying pixel
      inside.values[i] = 1;
      height.values[i] = static_cast<float>(hf);
      if (hf >= min_cloth) cloth.values[i] = 1, ++cloth_count;
    }
    Polygon contour;
    cv::Point2f corners[4];
    rect.points(corners);
    for (const auto& k : corners) {
      Eigen::Vector3d q = k.x * u + k.y * v;                    // on the plane through the origin
      q += (-ground.offset + h_rim) * ground.normal;             // lifted onto the rim
      contour.vertices.push_back(q);
    }
    if (ctx.debug()) {
      cv::Mat img = vis::mask_image(c, inside.values, {60, 200, 60});
      for (int r = 0; r < H; ++r)
        for (int k = 0; k < W; ++k)
          if (rim_mask.at<uchar>(r, k)) cv::rectangle(img, {3 * k, 3 * r}, {3 * k + 2, 3 * r + 2}, {40, 40, 230}, cv::FILLED);
      if (auto K = estimate_pinhole(c)) vis::draw_polyline(img, *K, contour.vertices, {0, 230, 255}, 3, true, 2);
      vis::save_png(ctx.debug_path("segmentation.png"), img);
    }
    ctx.output("inside", std::move(inside));
    ctx.output("plane", floor);
    ctx.output("contour", std::move(contour));
    ctx.output("height", std::move(height));
    ctx.output("cloth", std::move(cloth));
    if (cloth_count < static_cast<std::size_t>(p_.integer("min_cloth_points")))
      ctx.end_frame("nothing_to_grasp", "the bin is empty: " + std::to_string(cloth_count) + " points rise more than " +
                                            std::to_string(static_cast<int>(min_cloth * 100)) + " cm above its floor");
  }

 private:
  ParamValues p_;
};

CREASE_PLUGIN(BinSegmenter)
