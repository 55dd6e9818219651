// Path builder `supervoxel_spline` (the paper, section III-A): supervoxels (PCL
// SupervoxelClustering, Papon et al. 2013) of the segmented entropy map projected on the
// reference plane -> graph (centroids, adjacency, mean wrinkledness) -> one path per connected
// component -> path nodes back in 3D -> a degree-2 spline through them.
#include "wrinkle_path.hpp"

#include <crease/perception/debug_image.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>

#include <map>
#include <opencv2/imgproc.hpp>
#include <pcl/point_types.h>
#include <pcl/segmentation/supervoxel_clustering.h>

using namespace crease;

namespace {
// The plugin's parameters, declared once (crease/param_struct.hpp).
struct Params {
  double voxel_resolution = 0.005;
  double seed_resolution = 0.02;
  double spatial_importance = 1.0;
  double kappa = 1.0;
  double mu = M_PI;
  double min_score = 0.0;
  long long degree = 2;
  long long min_nodes = 2;
  long long min_points_per_node = 3;

  template <class A>
  void describe(A& a) {
    a.real("voxel_resolution", voxel_resolution, "m", 0.001, 0.05, "supervoxel voxel size");
    a.real("seed_resolution", seed_resolution, "m", 0.004, 0.2, "supervoxel seed spacing (node spacing of the graph)");
    a.real("spatial_importance", spatial_importance, "", 0.0, 10.0,
           "supervoxel spatial weight (colour and normal weights are 0 on the flat projection)");
    a.real("kappa", kappa, "", 0.0, 50.0, "Von Mises concentration (paper: 1)");
    a.real("mu", mu, "rad", 0.0, 2 * M_PI, "Von Mises mean turn angle (paper: pi = straight on)");
    a.real("min_score", min_score, "", 0.0, 1e6, "growth stops when no candidate scores above this (paper: 0)");
    a.integer("degree", degree, 1, 5, "spline degree (paper: 2)");
    a.integer("min_nodes", min_nodes, 2, 100, "paths with fewer nodes give no spline");
    a.integer("min_points_per_node", min_points_per_node, 1, 1000, "supervoxels with fewer points are dropped");
  }
};
}  // namespace

class SupervoxelSpline final : public Stage {
 public:
  static PluginInfo info() {
    return {"supervoxel_spline",
            PluginKind::path,
            "Supervoxel graph of the segmented entropy map, Von Mises path growing per component, degree-2 splines",
            {port<Cloud>("cloud", "organised cloud"), port<Plane>("plane", "reference plane"),
             port<PointMask>("segmented", "points of the segmented entropy map"),
             port<ScalarField>("wrinkledness", "node intensity source (mean over a supervoxel)")},
            {port<Graph>("graph", "supervoxel graph: nodes (3D + projected centroids, intensity, component), edges"),
             port<SplineSet>("splines", "one spline per path (sensor frame)")},
            crease::param_specs<Params>()};
  }
  void configure(const ParamValues& p) override {
    const Params params = crease::read_params<Params>(p);
    p_ = crease::read_params<Params>(p);
    if (params.seed_resolution <= params.voxel_resolution) throw Error("seed_resolution must exceed voxel_resolution");
  }
  void process(StageContext& ctx) override {
    const Cloud& c = ctx.input<Cloud>("cloud");
    const Plane& pl = ctx.input<Plane>("plane");
    const auto& seg = ctx.input<PointMask>("segmented").values;
    const auto& w = ctx.input<ScalarField>("wrinkledness").values;
    Eigen::Vector3d u, v;
    pl.basis(u, v);
    // Projected points in plane coordinates (z = 0), remembering their cloud index.
    pcl::PointCloud<pcl::PointXYZRGBA>::Ptr flat(new pcl::PointCloud<pcl::PointXYZRGBA>);
    std::vector<std::size_t> index;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!seg[i] || !c.valid(i)) continue;
      Eigen::Vector3d q = c.points[i].cast<double>();
      pcl::PointXYZRGBA p;
      p.x = static_cast<float>(q.dot(u));
      p.y = static_cast<float>(q.dot(v));
      p.z = 0.f;
      p.rgba = 0xffffffff;
      flat->push_back(p);
      index.push_back(i);
    }
    Graph g;
    SplineSet splines;
    if (flat->size() >= 3) {
      pcl::SupervoxelClustering<pcl::PointXYZRGBA> svc(static_cast<float>(p_.voxel_resolution),
                                                       static_cast<float>(p_.seed_resolution));
      svc.setUseSingleCameraTransform(false);  // the projected points do not come from a camera
      svc.setInputCloud(flat);
      svc.setSpatialImportance(static_cast<float>(p_.spatial_importance));
      svc.setColorImportance(0.f);
      svc.setNormalImportance(0.f);
      std::map<std::uint32_t, pcl::Supervoxel<pcl::PointXYZRGBA>::Ptr> clusters;
      svc.extract(clusters);
      auto labelled = svc.getLabeledCloud();  // one label per input point (0 = unassigned)
      std::map<std::uint32_t, std::vector<std::size_t>> members;
      for (std::size_t k = 0; k < labelled->size() && k < index.size(); ++k)
        if (labelled->points[k].label != 0) members[labelled->points[k].label].push_back(index[k]);
      std::map<std::uint32_t, int> node_of;
      for (const auto& [label, idx] : members) {
        if (idx.size() < static_cast<std::size_t>(p_.min_points_per_node)) continue;
        Graph::Node node;
        double wsum = 0;
        int wn = 0;
        for (auto i : idx) {
          node.position += c.points[i].cast<double>();
          if (std::isfinite(w[i])) wsum += w[i], ++wn;
        }
        node.position /= static_cast<double>(idx.size());
        node.projected = pl.project(node.position);
        node.intensity = wn ? wsum / wn : 0.0;
        node.point_count = static_cast<int>(idx.size());
        node_of[label] = static_cast<int>(g.nodes.size());
        g.nodes.push_back(node);
      }
      std::multimap<std::uint32_t, std::uint32_t> adjacency;
      svc.getSupervoxelAdjacency(adjacency);
      for (const auto& [a, b] : adjacency) {
        auto ia = node_of.find(a), ib = node_of.find(b);
        if (ia == node_of.end() || ib == node_of.end() || ia->second == ib->second) continue;
        std::pair<int, int> e(std::min(ia->second, ib->second), std::max(ia->second, ib->second));
        if (std::find(g.edges.begin(), g.edges.end(), e) == g.edges.end()) g.edges.push_back(e);
      }
      wrinkle::label_components(g);
      wrinkle::PathRules rules{p_.mu, p_.kappa, p_.min_score};
      int id = 0;
      for (const auto& path : wrinkle::build_paths(g, rules)) {
        if (path.size() < static_cast<std::size_t>(p_.min_nodes)) continue;
        std::vector<Eigen::Vector3d> pts;
        for (int k : path) pts.push_back(g.nodes[k].position);
        splines.splines.push_back(wrinkle::fit_spline(pts, static_cast<int>(p_.degree), id++));
      }
    }
    if (ctx.debug()) draw(ctx, c, g, splines);
    std::size_t count = splines.splines.size();
    ctx.output("graph", std::move(g));
    ctx.output("splines", std::move(splines));
    if (count == 0) ctx.end_frame("nothing_to_grasp", "no wrinkle path of at least " + std::to_string(p_.min_nodes) + " nodes");
  }

 private:
  static void draw(StageContext& ctx, const Cloud& c, const Graph& g, const SplineSet& s) {
    auto K = estimate_pinhole(c);
    if (!K) return;
    cv::Mat img = vis::depth_image(c);
    double imax = 1e-9;
    for (const auto& n : g.nodes) imax = std::max(imax, n.intensity);
    for (const auto& [a, b] : g.edges)
      cv::line(img, vis::to_pixel(*K, g.nodes[a].position), vis::to_pixel(*K, g.nodes[b].position), {200, 200, 0}, 1, cv::LINE_AA);
    cv::Mat lut(1, 1, CV_8U);
    for (const auto& n : g.nodes) {
      lut.at<uchar>(0) = static_cast<uchar>(255 * n.intensity / imax);
      cv::Mat col;
      cv::applyColorMap(lut, col, cv::COLORMAP_TURBO);
      auto cc = col.at<cv::Vec3b>(0);
      cv::circle(img, vis::to_pixel(*K, n.position), 4, cv::Scalar(cc[0], cc[1], cc[2]), cv::FILLED, cv::LINE_AA);
    }
    vis::save_png(ctx.debug_path("graph.png"), img);
    cv::Mat sp = vis::depth_image(c);
    for (const auto& spl : s.splines) {
      std::vector<Eigen::Vector3d> pts;
      for (int k = 0; k <= 100; ++k) pts.push_back(spl.evaluate(k / 100.0));
      vis::draw_polyline(sp, *K, pts, vis::palette(spl.id), 3, false, 2);
      for (const auto& n : spl.nodes) cv::circle(sp, vis::to_pixel(*K, n), 3, vis::palette(spl.id), cv::FILLED, cv::LINE_AA);
    }
    vis::save_png(ctx.debug_path("splines.png"), sp);
  }
  Params p_;
};
CREASE_PLUGIN(SupervoxelSpline)
