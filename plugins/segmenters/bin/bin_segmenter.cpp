// Segmenter `bin`: finds a rectangular bin in an organised cloud (any yaw, partly visible, rim
// partly hidden by cloth, camera not level), keeps the points inside it, finds the bin-floor
// reference plane and gives every kept point its height above the floor. Steps:
//
// 1. Ground: the dominant plane (PCL RANSAC), the ground or the bin floor; it gives "up".
// 2. Rim height: occluding depth edges high above that plane vote (histogram mode).
// 3. Rim points: image components at rim height, merged while the union still fits a rim.
// 4. Rim rectangle, side by side: orientation from the points' hull, refined so that the walls'
//    projections are sharpest; each side placed at the median, over 2 cm cells along it, of the
//    cell's outermost rim point, so that cloth lying over part of a side (a blob at rim height)
//    does not move it. A side that is not seen is placed from the opposite one and the known bin
//    size (`bin_length`, `bin_width`), when given. The report says how much of the rim was seen.
// 5. Floor: the low percentile of the points inside the walls (the floor margins along the walls
//    count), refined by a trimmed plane fit. With the bin depth known (`bin_depth`), a floor
//    found higher than the rim minus that depth is cloth covering the floor: the floor is then
//    the rim plane lowered by the depth. The floor is never fitted on cloth that covers it.
// 6. Cloth: kept points min_cloth_height above the floor. When there are too few, a thin cloth
//    lying flat is looked for in the locally averaged height (thin_cloth_height); only when there
//    is none either is the bin empty.
#include <crease/perception/debug_image.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>

#include <Eigen/Eigenvalues>

#include <opencv2/imgproc.hpp>
#include <pcl/ModelCoefficients.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <array>
#include <map>
#include <optional>

using namespace crease;

namespace {

// PCL RANSAC plane through `pts`, unit normal; false when none. `inliers` gets their count.
bool sac_plane(const pcl::PointCloud<pcl::PointXYZ>::Ptr& pts, double threshold, Plane& out, std::size_t* inliers = nullptr) {
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(threshold);
  seg.setMaxIterations(200);
  seg.setInputCloud(pts);
  pcl::PointIndices in;
  pcl::ModelCoefficients coef;
  seg.segment(in, coef);
  if (coef.values.size() != 4) return false;
  out.normal = Eigen::Vector3d(coef.values[0], coef.values[1], coef.values[2]);
  const double n = out.normal.norm();
  out.normal /= n;
  out.offset = coef.values[3] / n;
  if (inliers) *inliers = in.indices.size();
  return true;
}

Plane ransac_plane(const Cloud& c, double threshold, int stride) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr pts(new pcl::PointCloud<pcl::PointXYZ>);
  for (std::uint32_t r = 0; r < c.height; r += stride)
    for (std::uint32_t k = 0; k < c.width; k += stride) {
      const auto& p = c.points[r * c.width + k];
      if (std::isfinite(p.z())) pts->push_back({p.x(), p.y(), p.z()});
    }
  if (pts->size() < 100) throw InputError("too few valid points (" + std::to_string(pts->size()) + ") to find a plane");
  Plane pl;
  if (!sac_plane(pts, threshold, pl)) throw InputError("no dominant plane found");
  if (pl.offset < 0) {  // camera (origin) on the positive side: the normal points up, toward it
    pl.normal = -pl.normal;
    pl.offset = -pl.offset;
  }
  return pl;
}

// Least-squares plane through points, oriented like `like`; false when it tilts > 15 deg from it.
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
  if (n.dot(like.normal) < std::cos(0.26)) return false;
  out.normal = n;
  out.offset = -n.dot(mean);
  return true;
}

// The rim as a rectangle in the ground plane's (u, v) coordinates, fitted side by side.
struct RimFit {
  cv::Point2f centre;
  double angle = 0;                     // rad, of the rectangle's first axis
  double half[2] = {0, 0};              // half sizes along the first and second axis
  std::array<double, 4> coverage{};     // +a, -a, +b, -b: fraction of each side's cells seen
  std::array<bool, 4> from_prior{};     // side placed from the opposite one and the known size
  double ring_fraction = 0;             // rim points within the band of the border
  double rim_seen = 0;                  // seen fraction of the perimeter
  int sides_seen = 0;
  double long_side() const { return 2 * std::max(half[0], half[1]); }
  double short_side() const { return 2 * std::min(half[0], half[1]); }
  double ca = 1, sa = 0;                // cos and sin of angle (set_angle)
  void set_angle(double a) { angle = a, ca = std::cos(a), sa = std::sin(a); }
  Eigen::Vector2d to_rect(double x, double y) const {
    const double dx = x - centre.x, dy = y - centre.y;
    return {ca * dx + sa * dy, -sa * dx + ca * dy};
  }
  cv::Point2f corner(int sx, int sy) const {
    const double ca = std::cos(angle), sa = std::sin(angle), a = sx * half[0], b = sy * half[1];
    return {static_cast<float>(centre.x + ca * a - sa * b), static_cast<float>(centre.y + sa * a + ca * b)};
  }
};

struct RimPrior {
  double length = 0, width = 0;  // outer rim size, 0 = unknown
};

constexpr double kCell = 0.02;        // m, cells along a side
constexpr double kMinCoverage = 0.25;  // a side with fewer of its cells seen is "not seen"

RimFit fit_rim(const std::vector<cv::Point2f>& pts, double band, const RimPrior& prior, std::optional<double> fixed_angle = std::nullopt) {
  RimFit f;
  const cv::RotatedRect r0 = cv::minAreaRect(pts);
  f.centre = r0.center;
  // Orientation: the hull's, refined within +-4 deg to where the walls project sharpest.
  double best_score = -1, best_angle = r0.angle * M_PI / 180.0;
  // Orientation: where the walls project sharpest (sum of squared 1 cm histogram counts along
  // both axes). The hull's angle misleads when the view cuts the ring, so the search covers the
  // whole quarter turn in 2 deg steps, then 0.5 deg steps around the best. Vectors, not maps.
  constexpr int kBins = 500;  // +-2.5 m, far beyond max_side
  std::vector<int> ha(kBins), hb(kBins);
  auto sharpness = [&](double a) {
    const double ca = std::cos(a), sa = std::sin(a);
    std::fill(ha.begin(), ha.end(), 0);
    std::fill(hb.begin(), hb.end(), 0);
    for (const auto& p : pts) {
      const double dx = p.x - f.centre.x, dy = p.y - f.centre.y;
      ++ha[std::clamp(static_cast<int>(std::lround((ca * dx + sa * dy) / 0.01)) + kBins / 2, 0, kBins - 1)];
      ++hb[std::clamp(static_cast<int>(std::lround((-sa * dx + ca * dy) / 0.01)) + kBins / 2, 0, kBins - 1)];
    }
    double s = 0;
    for (int b = 0; b < kBins; ++b) s += static_cast<double>(ha[b]) * ha[b] + static_cast<double>(hb[b]) * hb[b];
    return s;
  };
  if (!fixed_angle) {
    const double deg = M_PI / 180.0;
    for (int k = 0; k < 45; ++k)
      if (double s = sharpness(k * 2 * deg); s > best_score) best_score = s, best_angle = k * 2 * deg;
    const double coarse = best_angle;
    for (int k = -3; k <= 3; ++k)
      if (double s = sharpness(coarse + k * 0.5 * deg); s > best_score) best_score = s, best_angle = coarse + k * 0.5 * deg;
  }
  f.set_angle(fixed_angle ? *fixed_angle : best_angle);
  // Sides: per 2 cm cell along a side, the cell's outermost point on that side's half; the side
  // is the median of those, and its coverage the fraction of cells within the band of it.
  std::vector<Eigen::Vector2d> q(pts.size());
  double lo[2] = {1e9, 1e9}, hi[2] = {-1e9, -1e9};
  for (std::size_t i = 0; i < pts.size(); ++i) {
    q[i] = f.to_rect(pts[i].x, pts[i].y);
    for (int d = 0; d < 2; ++d) lo[d] = std::min(lo[d], q[i][d]), hi[d] = std::max(hi[d], q[i][d]);
  }
  double side_pos[4];
  for (int s = 0; s < 4; ++s) {
    const int d = s / 2, o = 1 - d;             // axis across the side, axis along it
    const double sign = s % 2 == 0 ? 1.0 : -1.0;
    const double mid = 0.5 * (lo[d] + hi[d]);
    const int cells = std::max(1, static_cast<int>(std::ceil((hi[o] - lo[o]) / kCell)));
    std::vector<double> outer(cells, -1e9);
    for (const auto& p : q) {
      if (sign * (p[d] - mid) <= 0) continue;
      const int c = std::clamp(static_cast<int>((p[o] - lo[o]) / kCell), 0, cells - 1);
      outer[c] = std::max(outer[c], sign * p[d]);
    }
    std::vector<double> seen;
    for (double v : outer)
      if (v > -1e8) seen.push_back(v);
    if (seen.empty()) {
      side_pos[s] = sign > 0 ? hi[d] : lo[d];
      f.coverage[s] = 0;
      continue;
    }
    std::nth_element(seen.begin(), seen.begin() + seen.size() / 2, seen.end());
    const double med = seen[seen.size() / 2];
    side_pos[s] = sign * med;
    int near = 0;
    for (double v : outer) near += v > -1e8 && std::abs(v - med) < band;
    f.coverage[s] = static_cast<double>(near) / cells;
  }
  // Unseen sides from the opposite side and the known size (the longer measured axis is the length).
  for (int d = 0; d < 2; ++d) {
    const double measured = side_pos[2 * d] - side_pos[2 * d + 1];
    const bool a_is_long = (side_pos[0] - side_pos[1]) >= (side_pos[2] - side_pos[3]);
    const double known = (d == 0) == a_is_long ? prior.length : prior.width;
    const bool seen_p = f.coverage[2 * d] >= kMinCoverage, seen_m = f.coverage[2 * d + 1] >= kMinCoverage;
    if (known > 0 && seen_p != seen_m && std::abs(measured - known) > band) {
      if (seen_p) side_pos[2 * d + 1] = side_pos[2 * d] - known, f.from_prior[2 * d + 1] = true;
      else side_pos[2 * d] = side_pos[2 * d + 1] + known, f.from_prior[2 * d] = true;
    }
  }
  const double ca = f.ca, sa = f.sa;
  const double ma = 0.5 * (side_pos[0] + side_pos[1]), mb = 0.5 * (side_pos[2] + side_pos[3]);
  f.centre = {static_cast<float>(f.centre.x + ca * ma - sa * mb), static_cast<float>(f.centre.y + sa * ma + ca * mb)};
  f.half[0] = 0.5 * (side_pos[0] - side_pos[1]);
  f.half[1] = 0.5 * (side_pos[2] - side_pos[3]);
  int on = 0;
  for (const auto& p : pts) {
    const Eigen::Vector2d r = f.to_rect(p.x, p.y);
    on += std::abs(std::min(f.half[0] - std::abs(r.x()), f.half[1] - std::abs(r.y()))) < band;
  }
  f.ring_fraction = static_cast<double>(on) / std::max<std::size_t>(1, pts.size());
  double seen_len = 0;
  for (int s = 0; s < 4; ++s) {
    f.sides_seen += f.coverage[s] >= kMinCoverage;
    seen_len += f.coverage[s] * 2 * f.half[1 - s / 2];
  }
  f.rim_seen = seen_len / std::max(1e-9, 4 * (f.half[0] + f.half[1]));
  return f;
}

}  // namespace

namespace {
// The plugin's parameters, declared once (crease/param_struct.hpp).
struct Params {
  double edge_jump = 0.02;
  double plane_threshold = 0.01;
  double min_bin_height = 0.04;
  double max_bin_height = 0.30;
  double rim_tolerance = 0.015;
  long long rim_gap_px = 2;
  double min_side = 0.20;
  double max_side = 1.20;
  double ring_band = 0.04;
  double min_ring_fraction = 0.6;
  long long min_sides_seen = 2;
  double bin_length = 0.0;
  double bin_width = 0.0;
  double bin_depth = 0.0;
  double floor_tolerance = 0.003;
  double wall_thickness = 0.025;
  double wall_margin = 0.05;
  double rim_clearance = 0.01;
  double floor_percentile = 0.02;
  double floor_band = 0.012;
  double min_cloth_height = 0.03;
  long long min_cloth_points = 150;
  double thin_cloth_height = 0.004;
  long long min_thin_cloth_points = 800;

  template <class A>
  void describe(A& a) {
    a.real("edge_jump", edge_jump, "m", 0.005, 0.2,
           "range jump between neighbour pixels that marks a depth discontinuity (method: ~2 cm)");
    a.real("plane_threshold", plane_threshold, "m", 0.001, 0.05, "RANSAC inlier distance for the dominant plane");
    a.real("min_bin_height", min_bin_height, "m", 0.01, 1.0, "lowest rim height above the dominant plane");
    a.real("max_bin_height", max_bin_height, "m", 0.05, 2.0, "highest rim height above the dominant plane (method: 0.3 m)");
    a.real("rim_tolerance", rim_tolerance, "m", 0.002, 0.1, "half-width of the rim height band");
    a.integer("rim_gap_px", rim_gap_px, 0, 10, "rim gaps up to this many pixels are closed before labelling the ring");
    a.real("min_side", min_side, "m", 0.05, 3.0, "shortest accepted bin side");
    a.real("max_side", max_side, "m", 0.1, 5.0, "longest accepted bin side");
    a.real("ring_band", ring_band, "m", 0.005, 0.2, "rim points must lie this close to the rectangle border");
    a.real("min_ring_fraction", min_ring_fraction, "", 0.1, 1.0,
           "fraction of rim points that must lie in the band (a ring, not a blob; cloth over the rim lowers it)");
    a.integer("min_sides_seen", min_sides_seen, 1, 4, "rim sides that must be seen (a quarter of their length or more)");
    a.real("bin_length", bin_length, "m", 0.0, 5.0, "outer rim length when known (0 = unknown): places a side that is not seen");
    a.real("bin_width", bin_width, "m", 0.0, 5.0, "outer rim width when known (0 = unknown)");
    a.real("bin_depth", bin_depth, "m", 0.0, 2.0, "rim top to floor when known (0 = unknown): the floor when cloth covers it");
    a.real("floor_tolerance", floor_tolerance, "m", 0.001, 0.1,
           "a floor found this much higher than rim minus bin_depth is cloth covering it (a thin cloth is 3-6 mm)");
    a.real("wall_thickness", wall_thickness, "m", 0.0, 0.2,
           "from the rim's outer edge to the inner wall face: the floor is looked for inside it");
    a.real("wall_margin", wall_margin, "m", 0.0, 0.3, "padding from the rim's outer edge to the kept interior (method: 5 cm)");
    a.real("rim_clearance", rim_clearance, "m", 0.0, 0.1, "kept points lie at least this far below the rim");
    a.real("floor_percentile", floor_percentile, "", 0.0, 0.5, "height percentile, inside the walls, taken as the floor level");
    a.real("floor_band", floor_band, "m", 0.002, 0.05, "points this close to the floor level fit the floor plane");
    a.real("min_cloth_height", min_cloth_height, "m", 0.0, 0.3,
           "cloth must rise this far above the floor to be worth grasping (method: 3 cm)");
    a.integer("min_cloth_points", min_cloth_points, 1, std::nullopt, "fewer cloth points than this: look for a thin cloth");
    a.real("thin_cloth_height", thin_cloth_height, "m", 0.0, 0.1,
           "a thin cloth's locally averaged height above the floor (0 = never look)");
    a.integer("min_thin_cloth_points", min_thin_cloth_points, 1, std::nullopt, "fewer thin-cloth points than this = empty bin");
  }
};
}  // namespace

class BinSegmenter final : public Stage {
 public:
  static PluginInfo info() {
    return {"bin",
            PluginKind::segmenter,
            "Finds the bin (rim sides -> rectangle, also when cloth hides part of it), keeps the points inside it and finds the bin-floor plane",
            {port<Cloud>("cloud", "organised scene cloud")},
            {port<PointMask>("inside", "points inside the bin (margin from the walls, below the rim)"),
             port<Plane>("plane", "bin-floor reference plane, normal pointing up (into the bin, toward the camera)"),
             port<Polygon>("contour", "the bin's top contour (rim rectangle corners)"),
             port<ScalarField>("height", "height of every kept point above the floor (m); NaN elsewhere"),
             port<PointMask>("cloth", "kept points at least min_cloth_height above the floor (thin_cloth_height for a thin cloth)"),
             port<Report>("bin", "rim_seen (fraction of the perimeter), sides_seen, sides_from_prior, bin length/width/depth, floor_source (fitted, rim_depth), cloth_points, thin_cloth")},
            crease::param_specs<Params>()};
  }

  void configure(const ParamValues& p) override {
    const Params params = crease::read_params<Params>(p);
    p_ = crease::read_params<Params>(p);
    if (params.min_side >= params.max_side) throw Error("min_side must be smaller than max_side");
    if (params.min_bin_height >= params.max_bin_height) throw Error("min_bin_height must be smaller than max_bin_height");
    if (params.wall_thickness > params.wall_margin) throw Error("wall_thickness must not exceed wall_margin");
    prior_.length = std::max(params.bin_length, params.bin_width);
    prior_.width = std::min(params.bin_length, params.bin_width);
  }

  void process(StageContext& ctx) override {
    const Cloud& c = ctx.input<Cloud>("cloud");
    if (!c.organized()) throw InputError("the bin segmenter needs an organised cloud (got " + std::to_string(c.width) + " x " + std::to_string(c.height) + ")");
    Work w(c);
    // The steps of the file's header comment; each returns why there is no bin, if there is none.
    fit_ground(w);
    std::optional<std::string> no_bin = find_rim_height(w);
    if (!no_bin) {
      refine_up_from_rim(w);
      no_bin = find_rim_rectangle(w);
    }
    if (!no_bin) no_bin = find_floor(w);
    if (!no_bin && w.interior.size() < 100) no_bin = "the rim encloses almost no visible points";
    if (no_bin) {
      if (ctx.debug()) {
        std::vector<std::uint8_t> m(w.n, 0);
        for (std::size_t i = 0; i < w.n; ++i)
          m[i] = w.rim_mask.at<uchar>(static_cast<int>(i / w.W) / w.sub, static_cast<int>(i % w.W) / w.sub) != 0;
        vis::save_png(ctx.debug_path("segmentation.png"), vis::mask_image(c, m, {40, 40, 230}));
      }
      w.report.set_text("reason", *no_bin);
      ctx.output("bin", w.report);
      return ctx.end_frame("no_bin", "no bin found: " + *no_bin);
    }
    segment_cloth(w);
    Polygon contour = rim_contour(w);
    if (ctx.debug()) draw(ctx, w, contour);
    const std::size_t cloth_count = w.cloth_count;
    ctx.output("inside", std::move(w.inside));
    ctx.output("plane", w.floor);
    ctx.output("contour", std::move(contour));
    ctx.output("height", std::move(w.height));
    ctx.output("cloth", std::move(w.cloth));
    ctx.output("bin", w.report);
    if (cloth_count < static_cast<std::size_t>(w.thin ? 1 : p_.min_cloth_points))
      ctx.end_frame("nothing_to_grasp", "the bin is empty: " + std::to_string(cloth_count) + " points rise more than " +
                                            std::to_string(static_cast<int>(p_.min_cloth_height * 100)) +
                                            " cm above its floor, and no thin cloth lies on it");
  }

 private:
  /// One frame's state, handed from step to step.
  struct Work {
    explicit Work(const Cloud& cloud)
        : c(cloud), W(static_cast<int>(cloud.width)), H(static_cast<int>(cloud.height)), n(cloud.size()),
          // The rim's image work (mask, components, fits) is done on every `sub`-th pixel of both
          // axes: as many pixels at 640x480 as at 224x171 (sub = 1 there).
          sub(std::max(1, W / 224)), Ws((W + sub - 1) / sub), Hs((H + sub - 1) / sub), rim_mask(Hs, Ws, CV_8U, cv::Scalar(0)) {}
    const Cloud& c;
    const int W, H;
    const std::size_t n;
    const int sub, Ws, Hs;
    Report report;
    Plane ground;                        // 1, then 2b: "up" and the heights' zero
    std::vector<float> h;                // heights above `ground`
    std::vector<std::size_t> edge_index; // 2: occluding edges high above the ground
    double h_rim = 0;                    // 2
    cv::Mat rim_mask;                    // 3: pixels at rim height (`sub` lattice)
    Eigen::Vector3d u, v;                // in-plane axes of `ground`
    RimFit fit;                          // 4
    Plane rim_plane;                     // 4
    std::vector<std::size_t> inner, interior;  // 5: inside the walls; kept interior
    Plane floor;                         // 5
    std::string floor_source = "fitted"; // 5
    PointMask inside, cloth;             // 6
    ScalarField height;                  // 6
    std::size_t cloth_count = 0;         // 6
    bool thin = false;                   // 6
    Eigen::Vector2d rect_coords(std::size_t i) const {
      const Eigen::Vector3d q = c.points[i].cast<double>();
      return fit.to_rect(q.dot(u), q.dot(v));
    }
    void measure_heights() {
      h.assign(n, std::numeric_limits<float>::quiet_NaN());
      for (std::size_t i = 0; i < n; ++i)
        if (c.valid(i)) h[i] = static_cast<float>(ground.signed_distance(c.points[i].cast<double>()));
    }
  };

  // 1. Ground. RANSAC on every 3rd pixel of both axes (~4k points of a 224x171 frame; the
  // plane only gives "up" and the heights' zero).
  void fit_ground(Work& w) const {
    w.ground = ransac_plane(w.c, p_.plane_threshold, std::max(3, w.W / 75));
    w.measure_heights();
  }

  // 2. Near side of occluding edges, high above the dominant plane, vote for the rim height.
  std::optional<std::string> find_rim_height(Work& w) const {
    const Cloud& c = w.c;
    const int W = w.W, H = w.H, sub = w.sub, Ws = w.Ws, Hs = w.Hs;
    const std::size_t n = w.n;
    const auto& h = w.h;
    Report& report = w.report;
    const Plane& ground = w.ground;
    const double jump = p_.edge_jump, hmin = p_.min_bin_height, hmax = p_.max_bin_height;
    const double bin_w = 0.005;
    std::vector<int> hist(static_cast<std::size_t>(hmax / bin_w) + 2, 0);
    std::vector<std::size_t>& edge_index = w.edge_index;
    std::vector<float> range(n);  // once per pixel, not once per neighbour test
    for (std::size_t i = 0; i < n; ++i) range[i] = c.valid(i) ? c.points[i].norm() : std::numeric_limits<float>::quiet_NaN();
    for (int r = 1; r + 1 < H; ++r)
      for (int k = 1; k + 1 < W; ++k) {
        std::size_t i = static_cast<std::size_t>(r) * W + k;
        if (!std::isfinite(h[i]) || h[i] < hmin || h[i] > hmax) continue;
        const float ri = range[i];
        bool edge = false;
        for (std::size_t j : {i - 1, i + 1, i - W, i + W})
          edge |= !std::isfinite(range[j]) || range[j] - ri > jump;
        if (edge) ++hist[static_cast<std::size_t>(h[i] / bin_w)], edge_index.push_back(i);
      }
    int best = -1, best_count = 0;
    for (std::size_t b = 1; b + 1 < hist.size(); ++b) {
      int s = hist[b - 1] + hist[b] + hist[b + 1];
      if (s > best_count) best_count = s, best = static_cast<int>(b);
    }
    const int gap_px = static_cast<int>(p_.rim_gap_px);
    if (best < 0 || best_count < 50) return std::string("no rim-like depth edges high above the dominant plane");
    // A tall crumpled pile has occluding edges too, and may out-vote the rim. Candidates: local
    // maxima of the vote with at least 30% of the best count; the highest one whose points at that
    // height form a ring (its largest image component fits a rim of plausible size) wins; else the
    // best-voted one, as before.
    {
      const double band0 = p_.ring_band, tol0 = p_.rim_tolerance;
      Eigen::Vector3d u0, v0;
      ground.basis(u0, v0);
      auto ring_at = [&](int b) {
        const double hr = (b + 0.5) * bin_w;
        cv::Mat m(Hs, Ws, CV_8U, cv::Scalar(0)), closed0, lab, st, cen;
        for (int lr = 0; lr < Hs; ++lr)
          for (int lk = 0; lk < Ws; ++lk) {
            const std::size_t i = static_cast<std::size_t>(lr * sub) * W + lk * sub;
            if (std::isfinite(h[i]) && std::abs(h[i] - hr) < tol0) m.at<uchar>(lr, lk) = 255;
          }
        cv::dilate(m, closed0, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * gap_px + 1, 2 * gap_px + 1}));
        const int nl0 = cv::connectedComponentsWithStats(closed0, lab, st, cen, 8, CV_32S);
        int big = 0;
        for (int l = 1; l < nl0; ++l)
          if (st.at<int>(l, cv::CC_STAT_AREA) > (big ? st.at<int>(big, cv::CC_STAT_AREA) : 0)) big = l;
        if (!big) return false;
        std::vector<cv::Point2f> pts;
        for (int lr = 0; lr < Hs; ++lr)
          for (int lk = 0; lk < Ws; ++lk)
            if (m.at<uchar>(lr, lk) && lab.at<int>(lr, lk) == big) {
              const Eigen::Vector3d q = c.points[static_cast<std::size_t>(lr * sub) * W + lk * sub].cast<double>();
              pts.emplace_back(static_cast<float>(q.dot(u0)), static_cast<float>(q.dot(v0)));
            }
        if (pts.size() < 30) return false;
        const RimFit f = fit_rim(pts, band0, prior_);
        return f.ring_fraction >= p_.min_ring_fraction && f.long_side() <= p_.max_side && f.long_side() >= p_.min_side;
      };
      report.set("rim_height_not_best_voted", 0);
      const int limit = std::max(50, static_cast<int>(0.3 * best_count));
      auto votes = [&](int b) { return hist[b - 1] + hist[b] + hist[b + 1]; };
      for (int b = static_cast<int>(hist.size()) - 2; b >= 1; --b) {
        const int s = votes(b);
        if (s < limit || (b + 1 < static_cast<int>(hist.size()) - 1 && votes(b + 1) > s) || (b >= 2 && votes(b - 1) > s)) continue;  // not a local maximum
        if (b == best) break;  // reached the best-voted height: keep it
        if (ring_at(b)) {
          report.set("rim_height_not_best_voted", 1);
          best = b;
          break;
        }
      }
    }
    double rim_sum = 0;
    int rim_n = 0;
    for (int b = best - 1; b <= best + 1; ++b) rim_sum += hist[b] * (b + 0.5) * bin_w, rim_n += hist[b];
    w.h_rim = rim_sum / rim_n;
    return std::nullopt;
  }

  // 2b. "Up" from the rim itself. The dominant plane can tilt a few degrees (a floor covered by
  // one flat cloth, a sloped table), and then the rim's height varies by centimetres along it.
  // The occluding rim edges near the voted height give the rim plane; heights are re-measured
  // along its normal, the rim at h_rim.
  void refine_up_from_rim(Work& w) const {
    const Cloud& c = w.c;
    pcl::PointCloud<pcl::PointXYZ>::Ptr rim_edges(new pcl::PointCloud<pcl::PointXYZ>);
    for (std::size_t i : w.edge_index)
      if (std::abs(w.h[i] - w.h_rim) < 0.03) rim_edges->push_back({c.points[i].x(), c.points[i].y(), c.points[i].z()});
    Plane rp;
    std::size_t inliers = 0;
    if (rim_edges->size() >= 100 && sac_plane(rim_edges, 0.008, rp, &inliers) && inliers >= 0.5 * rim_edges->size()) {
      Eigen::Vector3d rn = rp.normal;
      double rd = rp.offset;
      if (rn.dot(w.ground.normal) < 0) rn = -rn, rd = -rd;
      if (rn.dot(w.ground.normal) > std::cos(0.26)) {  // within 15 deg of the ground's up
        w.ground.normal = rn;
        w.ground.offset = rd + w.h_rim;
        w.measure_heights();
        w.report.set("up_from_rim", 1);
      }
    }
  }

  // 3. Rim points: connected image components at rim height; 4. the rim rectangle from them.
  std::optional<std::string> find_rim_rectangle(Work& w) const {
    const Cloud& c = w.c;
    const int W = w.W, sub = w.sub, Ws = w.Ws, Hs = w.Hs;
    const auto& h = w.h;
    const double h_rim = w.h_rim;
    cv::Mat& rim_mask = w.rim_mask;
    Report& report = w.report;
    const Plane& ground = w.ground;
    const int gap_px = static_cast<int>(p_.rim_gap_px);
    const double tol = p_.rim_tolerance;
    for (int lr = 0; lr < Hs; ++lr) {
      std::uint8_t* row = rim_mask.ptr<std::uint8_t>(lr);
      for (int lk = 0; lk < Ws; ++lk) {
        const std::size_t i = static_cast<std::size_t>(lr * sub) * W + lk * sub;
        if (std::isfinite(h[i]) && std::abs(h[i] - h_rim) < tol) row[lk] = 255;
      }
    }
    // The rim is a thin band in the image, broken at corners and by flying pixels: close small
    // gaps before labelling, then keep only true rim pixels of the chosen components.
    cv::Mat closed, labels, stats, centroids;
    cv::dilate(rim_mask, closed, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * gap_px + 1, 2 * gap_px + 1}));
    int nl = cv::connectedComponentsWithStats(closed, labels, stats, centroids, 8, CV_32S);
    std::vector<int> order;
    for (int l = 1; l < nl; ++l)
      if (stats.at<int>(l, cv::CC_STAT_AREA) >= 30) order.push_back(l);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return stats.at<int>(a, cv::CC_STAT_AREA) > stats.at<int>(b, cv::CC_STAT_AREA); });
    if (order.empty()) return "no connected rim at height " + std::to_string(h_rim) + " m";

    Eigen::Vector3d& u = w.u;
    Eigen::Vector3d& v = w.v;
    ground.basis(u, v);
    std::vector<std::vector<cv::Point2f>> pieces(nl);
    std::vector<std::vector<std::size_t>> piece_index(nl);
    for (int lr = 0; lr < Hs; ++lr)
      for (int lk = 0; lk < Ws; ++lk) {
        if (!rim_mask.at<uchar>(lr, lk)) continue;
        const std::size_t i = static_cast<std::size_t>(lr * sub) * W + lk * sub;
        Eigen::Vector3d q = c.points[i].cast<double>();
        pieces[labels.at<int>(lr, lk)].emplace_back(static_cast<float>(q.dot(u)), static_cast<float>(q.dot(v)));
        piece_index[labels.at<int>(lr, lk)].push_back(i);
      }

    // 4. Rim rectangle. The ring may be broken into pieces (corners, cloth over it): pieces are
    // merged, largest first, while the union still fits a rim of plausible size.
    const double band = p_.ring_band;
    auto plausible = [&](const RimFit& f) { return f.ring_fraction >= p_.min_ring_fraction && f.long_side() <= p_.max_side; };
    std::vector<cv::Point2f> rim2d = pieces[order[0]];
    std::vector<std::size_t> rim_index = piece_index[order[0]];
    RimFit& fit = w.fit;
    fit = fit_rim(rim2d, band, prior_);
    for (std::size_t k = 1; k < order.size(); ++k) {
      std::vector<cv::Point2f> merged = rim2d;
      merged.insert(merged.end(), pieces[order[k]].begin(), pieces[order[k]].end());
      RimFit f = fit_rim(merged, band, prior_, fit.angle);  // orientation refined once, at the end
      if (plausible(f) && f.short_side() >= fit.short_side() - 1e-3) {
        rim2d = std::move(merged);
        rim_index.insert(rim_index.end(), piece_index[order[k]].begin(), piece_index[order[k]].end());
        fit = f;
      }
    }
    if (rim2d.size() != pieces[order[0]].size()) fit = fit_rim(rim2d, band, prior_);
    int from_prior = 0;
    for (bool b : fit.from_prior) from_prior += b;
    report.set("rim_seen", fit.rim_seen);
    report.set("sides_seen", fit.sides_seen);
    report.set("sides_from_prior", from_prior);
    report.set("bin_length_m", fit.long_side());
    report.set("bin_width_m", fit.short_side());
    report.set("ring_fraction", fit.ring_fraction);
    if (fit.short_side() < p_.min_side || fit.long_side() > p_.max_side)
      return "rim rectangle " + std::to_string(fit.long_side()) + " x " + std::to_string(fit.short_side()) +
                    " m is outside the accepted sizes";
    if (fit.ring_fraction < p_.min_ring_fraction)
      return "points at rim height form a blob, not a ring (" + std::to_string(int(100 * fit.ring_fraction)) +
                    "% on the border)";
    if (fit.sides_seen < p_.min_sides_seen)
      return "only " + std::to_string(fit.sides_seen) + " side(s) of the rim seen (" + std::to_string(int(100 * fit.rim_seen)) +
                    "% of it)";
    // The rim plane: through the rim points on the border (tilt of the rim, not of the ground).
    Plane& rim_plane = w.rim_plane;
    rim_plane = ground;
    rim_plane.offset = ground.offset - h_rim;
    {
      std::vector<Eigen::Vector3d> on_border;
      for (std::size_t i : rim_index) {
        const Eigen::Vector2d r = w.rect_coords(i);
        if (std::abs(std::min(fit.half[0] - std::abs(r.x()), fit.half[1] - std::abs(r.y()))) < 0.5 * band)
          on_border.push_back(c.points[i].cast<double>());
      }
      Plane fitted;
      if (on_border.size() > 200 && fit_plane(on_border, ground, fitted)) rim_plane = fitted;
    }
    return std::nullopt;
  }

  // 5. Floor, looked for inside the walls (its margins along them count), below the rim; one
  // pass also collects the kept interior (step 6). Floor statistics use the `sub` lattice.
  std::optional<std::string> find_floor(Work& w) const {
    const Cloud& c = w.c;
    const int W = w.W, sub = w.sub;
    const std::size_t n = w.n;
    const auto& h = w.h;
    const double h_rim = w.h_rim, tol = p_.rim_tolerance, hmin = p_.min_bin_height;
    const RimFit& fit = w.fit;
    const Plane& ground = w.ground;
    const Plane& rim_plane = w.rim_plane;
    const Eigen::Vector3d &u = w.u, &v = w.v;
    Report& report = w.report;
    std::vector<std::size_t>& inner = w.inner;
    std::vector<std::size_t>& interior = w.interior;
    const double clearance = p_.rim_clearance, wall = p_.wall_thickness, margin = p_.wall_margin;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(h[i]) || h[i] > h_rim - tol - clearance) continue;
      const Eigen::Vector2d r = w.rect_coords(i);
      const double dx = fit.half[0] - std::abs(r.x()), dy = fit.half[1] - std::abs(r.y());
      if (dx > margin && dy > margin) interior.push_back(i);
      if (dx > wall && dy > wall && (i / W) % sub == 0 && (i % W) % sub == 0) inner.push_back(i);
    }
    if (inner.size() < 100) return std::string("the rim encloses almost no visible points");
    std::vector<float> hi;
    hi.reserve(inner.size());
    for (auto i : inner) hi.push_back(h[i]);
    const std::size_t q = static_cast<std::size_t>(p_.floor_percentile * (hi.size() - 1));
    std::nth_element(hi.begin(), hi.begin() + q, hi.end());
    const double floor_level = hi[q];
    if (h_rim - floor_level < hmin) return "the inside is not lower than the rim (" + std::to_string(h_rim - floor_level) + " m)";
    Plane& floor = w.floor;
    floor = ground;
    floor.offset = ground.offset - floor_level;  // parallel fallback
    const double floor_band = p_.floor_band;
    {
      std::vector<Eigen::Vector3d> floor_pts;
      for (auto i : inner)
        if (std::abs(h[i] - floor_level) < floor_band) floor_pts.push_back(c.points[i].cast<double>());
      Plane fitted;
      if (floor_pts.size() > 200 && fit_plane(floor_pts, ground, fitted)) {
        // Trimmed refits: what lies more than 2 mm above the last fit leaves it (twice), so a
        // thin cloth beside the floor margins does not lift the floor (the fit ends ~1 mm low on
        // a bare floor, which only makes cloth look that much higher).
        floor = fitted;
        for (int pass = 0; pass < 2; ++pass) {
          std::vector<Eigen::Vector3d> low;
          for (const auto& p : floor_pts)
            if (floor.signed_distance(p) < 0.002) low.push_back(p);
          Plane refit;
          if (low.size() > 200 && fit_plane(low, ground, refit)) floor = refit;
        }
      }
    }
    std::string& floor_source = w.floor_source;
    // Depth of a floor below the rim, at the bin centre.
    const Eigen::Vector3d rim_centre = rim_plane.project(fit.centre.x * u + fit.centre.y * v - ground.offset * ground.normal);
    const double depth = p_.bin_depth;
    report.set("floor_found_depth_m", floor.signed_distance(rim_centre));
    if (depth > 0 && floor.signed_distance(rim_centre) < depth - p_.floor_tolerance) {
      floor = rim_plane;  // the floor found is too high: it is cloth covering the floor
      floor.offset = rim_plane.offset + depth;
      floor_source = "rim_depth";
    }
    report.set("floor_depth_m", floor.signed_distance(rim_centre));
    report.set_text("floor_source", floor_source);
    return std::nullopt;
  }

  // 6. Kept interior, heights above the floor, cloth.
  void segment_cloth(Work& w) const {
    const Cloud& c = w.c;
    const int W = w.W, H = w.H;
    const std::size_t n = w.n;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const auto& interior = w.interior;
    const Plane& floor = w.floor;
    Report& report = w.report;
    PointMask &inside = w.inside, &cloth = w.cloth;
    ScalarField& height = w.height;
    std::size_t& cloth_count = w.cloth_count;
    bool& thin = w.thin;
    inside.values.assign(n, 0);
    cloth.values.assign(n, 0);
    height.unit = "m";
    height.values.assign(n, nan);
    const double min_cloth = p_.min_cloth_height;
    for (auto i : interior) {
      double hf = floor.signed_distance(c.points[i].cast<double>());
      if (hf < -0.02) continue;  // below the floor: noise or flying pixel
      inside.values[i] = 1;
      height.values[i] = static_cast<float>(hf);
      if (hf >= min_cloth) cloth.values[i] = 1, ++cloth_count;
    }
    const double thin_h = p_.thin_cloth_height;
    if (cloth_count < static_cast<std::size_t>(p_.min_cloth_points) && thin_h > 0) {
      // A thin cloth lying flat rises a few mm: the height averaged over 5 x 5 pixels (noise
      // down ~5x) against the floor. Its largest connected region must be big enough.
      cv::Mat hv(H, W, CV_32F, cv::Scalar(0)), wv(H, W, CV_32F, cv::Scalar(0));
      for (auto i : interior)
        if (inside.values[i]) hv.at<float>(static_cast<int>(i / W), static_cast<int>(i % W)) = height.values[i], wv.at<float>(static_cast<int>(i / W), static_cast<int>(i % W)) = 1;
      cv::Mat hs, ws;
      cv::boxFilter(hv, hs, CV_32F, {5, 5}, {-1, -1}, false);
      cv::boxFilter(wv, ws, CV_32F, {5, 5}, {-1, -1}, false);
      cv::Mat thin_mask(H, W, CV_8U, cv::Scalar(0));
      for (auto i : interior) {
        const int r = static_cast<int>(i / W), k = static_cast<int>(i % W);
        if (inside.values[i] && ws.at<float>(r, k) >= 12 && hs.at<float>(r, k) / ws.at<float>(r, k) >= thin_h) thin_mask.at<uchar>(r, k) = 255;
      }
      cv::Mat tl, ts, tc;
      const int ntl = cv::connectedComponentsWithStats(thin_mask, tl, ts, tc, 8, CV_32S);
      int biggest = 0, area = 0;
      for (int l = 1; l < ntl; ++l)
        if (ts.at<int>(l, cv::CC_STAT_AREA) > area) area = ts.at<int>(l, cv::CC_STAT_AREA), biggest = l;
      report.set("thin_cloth_points", area);
      if (area >= p_.min_thin_cloth_points) {
        thin = true;
        cloth.values.assign(n, 0);
        cloth_count = 0;
        for (auto i : interior)
          if (tl.at<int>(static_cast<int>(i / W), static_cast<int>(i % W)) == biggest) cloth.values[i] = 1, ++cloth_count;
      }
    }
    report.set("thin_cloth", thin ? 1 : 0);
    // How well the sensor's gray and intensity channels tell cloth from the bin floor: the share
    // of cloth pixels outside the floor's 5-95% range (0 = not at all). Reported, not used yet.
    for (const auto& [name, channel] : {std::pair<const char*, const std::vector<float>*>{"gray", &c.gray}, {"intensity", &c.intensity}}) {
      if (channel->size() != n) continue;
      std::vector<float> on_floor, on_cloth;
      for (auto i : interior) {
        if (!inside.values[i] || !std::isfinite((*channel)[i])) continue;
        if (cloth.values[i]) on_cloth.push_back((*channel)[i]);
        else if (std::abs(height.values[i]) < 0.005) on_floor.push_back((*channel)[i]);
      }
      if (on_floor.size() < 100 || on_cloth.size() < 100) continue;
      std::sort(on_floor.begin(), on_floor.end());
      const float lo = on_floor[on_floor.size() / 20], hi = on_floor[on_floor.size() * 19 / 20];
      std::size_t out = 0;
      for (float g : on_cloth) out += g < lo || g > hi;
      report.set(std::string(name) + "_separation", static_cast<double>(out) / on_cloth.size());
    }
    report.set("cloth_points", static_cast<double>(cloth_count));
  }

  // The rim rectangle's corners, lifted onto the rim: the bin's outline for stages after.
  Polygon rim_contour(const Work& w) const {
    Polygon contour;
    for (auto [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
      const cv::Point2f k = w.fit.corner(sx, sy);
      Eigen::Vector3d p = k.x * w.u + k.y * w.v;                   // on the plane through the origin
      p += (-w.ground.offset + w.h_rim) * w.ground.normal;         // lifted onto the rim
      contour.vertices.push_back(p);
    }
    return contour;
  }

  void draw(StageContext& ctx, const Work& w, const Polygon& contour) const {
    const Cloud& c = w.c;
    const int W = w.W, sub = w.sub, Ws = w.Ws, Hs = w.Hs;
    const std::size_t n = w.n;
    const auto& rim_mask = w.rim_mask;
    const RimFit& fit = w.fit;
    cv::Mat img = vis::mask_image(c, w.inside.values, {60, 200, 60});
    for (int lr = 0; lr < Hs; ++lr)
      for (int lk = 0; lk < Ws; ++lk)
        if (rim_mask.at<uchar>(lr, lk)) cv::rectangle(img, {3 * sub * lk, 3 * sub * lr}, {3 * sub * lk + 2, 3 * sub * lr + 2}, {40, 40, 230}, cv::FILLED);
    for (std::size_t i = 0; i < n; ++i)
      if (w.thin && w.cloth.values[i]) cv::rectangle(img, {3 * static_cast<int>(i % W), 3 * static_cast<int>(i / W)}, {3 * static_cast<int>(i % W) + 1, 3 * static_cast<int>(i / W) + 1}, {230, 160, 40}, cv::FILLED);
    if (auto K = estimate_pinhole(c)) vis::draw_polyline(img, *K, contour.vertices, {0, 230, 255}, 3, true, 2);
    cv::putText(img, "rim seen " + std::to_string(static_cast<int>(std::lround(100 * fit.rim_seen))) + "%, floor " + w.floor_source + (w.thin ? ", thin cloth" : ""),
                {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {255, 255, 255}, 2);
    vis::save_png(ctx.debug_path("segmentation.png"), img);
  }

  Params p_;
  RimPrior prior_;
};

CREASE_PLUGIN(BinSegmenter)
