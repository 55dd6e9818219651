#include <cloud_io.hpp>
#include <crease/error.hpp>
#include <crease/geometry.hpp>
#include <crease/machine/model.hpp>

#include <Eigen/Eigenvalues>
#include <nanoflann.hpp>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>

namespace crease::machine {
namespace fs = std::filesystem;

namespace {
struct PointsAdaptor {
  const std::vector<Eigen::Vector3f>& pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i][static_cast<Eigen::Index>(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const { return false; }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor>, PointsAdaptor, 3>;

// Strict sidecar reading: every problem collected, each with file:line:col and key.
struct SidecarReader {
  std::string file;
  std::vector<Diagnostic> diags;
  void add(const YAML::Node& n, const std::string& key, const std::string& msg) {
    Diagnostic d;
    d.file = file;
    d.line = n.Mark().line + 1;
    d.column = n.Mark().column + 1;
    d.key = key;
    d.message = msg;
    diags.push_back(d);
  }
  std::optional<std::vector<double>> list(const YAML::Node& root, const std::string& key, std::size_t n) {
    const YAML::Node v = root[key];
    if (!v) {
      add(root, key, "missing");
      return std::nullopt;
    }
    if (!v.IsSequence() || v.size() != n) {
      add(v, key, "expected a list of " + std::to_string(n) + " numbers");
      return std::nullopt;
    }
    std::vector<double> out;
    for (const auto& e : v) {
      double x = 0;
      if (!e.IsScalar() || !YAML::convert<double>::decode(e, x) || !std::isfinite(x)) {
        add(e, key, "'" + (e.IsScalar() ? e.Scalar() : std::string("<not a scalar>")) + "' is not a finite number");
        return std::nullopt;
      }
      out.push_back(x);
    }
    return out;
  }
};

std::string fmt(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << std::setprecision(9) << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return s.str();
}
}  // namespace

std::string find_model(const std::string& name) {
  const fs::path p(name);
  const auto ext = p.extension().string();
  if (name.find('/') != std::string::npos || ext == ".pcd" || ext == ".ply") {
    if (!fs::exists(p)) throw InputError("machine model '" + name + "' does not exist");
    return name;
  }
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("CREASE_MODEL_PATH")) dirs.emplace_back(env);
  std::error_code ec;
  const auto exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(exe.parent_path() / ".." / "share" / "crease" / "models");
  std::string tried;
  for (const auto& d : dirs)
    for (const char* e : {".pcd", ".ply"}) {
      const auto f = d / name / (name + e);
      if (fs::exists(f)) return f.lexically_normal().string();
      tried += "\n  " + f.lexically_normal().string();
    }
  throw InputError("no machine model named '" + name + "'; looked in:" + tried +
                   "\n(build one with `crease model`, or give a path to a .pcd/.ply)");
}

std::string sidecar_path(const std::string& model_path) { return (fs::path(model_path).replace_extension(".yaml")).string(); }
bool has_sidecar(const std::string& model_path) { return fs::exists(sidecar_path(model_path)); }

std::vector<Eigen::Vector3f> voxel_downsample(const std::vector<Eigen::Vector3f>& points, double voxel_m) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr in(new pcl::PointCloud<pcl::PointXYZ>), out(new pcl::PointCloud<pcl::PointXYZ>);
  in->reserve(points.size());
  for (const auto& p : points) in->push_back({p.x(), p.y(), p.z()});
  pcl::VoxelGrid<pcl::PointXYZ> vg;
  vg.setInputCloud(in);
  const float v = static_cast<float>(voxel_m);
  vg.setLeafSize(v, v, v);
  vg.filter(*out);
  std::vector<Eigen::Vector3f> r;
  r.reserve(out->size());
  for (const auto& p : *out) r.emplace_back(p.x, p.y, p.z);
  return r;
}

// PCA normals with nanoflann radius queries: the model is built once (configure, `crease model`),
// and PCL's NormalEstimation over FLANN costs an OpenMP region per query on this machine.
std::vector<Eigen::Vector3f> estimate_normals(const std::vector<Eigen::Vector3f>& points, double radius_m,
                                              const Eigen::Vector3f& viewpoint) {
  PointsAdaptor ad{points};
  Tree tree(3, ad, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  std::vector<Eigen::Vector3f> normals(points.size(), Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  std::vector<std::pair<std::uint32_t, float>> hits;
  nanoflann::SearchParams sp;
  sp.sorted = false;
  const float r2 = static_cast<float>(radius_m * radius_m);
  for (std::size_t i = 0; i < points.size(); ++i) {
    hits.clear();
    tree.radiusSearch(points[i].data(), r2, hits, sp);
    if (hits.size() < 5) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& h : hits) mean += points[h.first].cast<double>();
    mean /= static_cast<double>(hits.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& h : hits) {
      const Eigen::Vector3d d = points[h.first].cast<double>() - mean;
      cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    Eigen::Vector3f n = es.eigenvectors().col(0).cast<float>();
    if (n.dot(viewpoint - points[i]) < 0) n = -n;
    normals[i] = n;
  }
  return normals;
}

std::vector<float> fuse_reflectance(const std::vector<Eigen::Vector3f>& model_points, const std::vector<ReflectanceSample>& samples,
                                    double normal_radius_m, double max_distance_m) {
  std::vector<float> out(model_points.size(), 0.f);
  if (model_points.empty() || samples.empty()) return out;
  const auto normals = estimate_normals(model_points, normal_radius_m, Eigen::Vector3f::Zero());
  PointsAdaptor ad{model_points};
  Tree tree(3, ad, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  std::vector<std::vector<float>> values(model_points.size());
  const float max2 = static_cast<float>(max_distance_m * max_distance_m);
  const float min_cos = static_cast<float>(std::cos(70.0 * M_PI / 180.0));
  for (const auto& s : samples) {
    std::uint32_t idx = 0;
    float d2 = 0;
    nanoflann::KNNResultSet<float, std::uint32_t> rs(1);
    rs.init(&idx, &d2);
    tree.findNeighbors(rs, s.point_M.data(), nanoflann::SearchParams());
    if (d2 > max2 || !normals[idx].allFinite() || !(s.intensity_r2 > 0)) continue;
    const float cosine = std::abs(normals[idx].dot(s.ray_M));
    if (cosine < min_cos) continue;
    values[idx].push_back(s.intensity_r2 / cosine);
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    auto& v = values[i];
    if (v.empty()) continue;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    out[i] = v[v.size() / 2];
  }
  return out;
}

MachineModel load_model(const std::string& path, bool geometry_required) {
  MachineModel m;
  m.path = path;
  if (path.empty()) throw InputError("machine model: no path given");
  const Cloud c = io::read_cloud(path);  // throws InputError naming the path
  const bool has_reflectance =
      c.intensity.size() == c.size() && std::any_of(c.intensity.begin(), c.intensity.end(), [](float v) { return v > 0; });
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.valid(i) && c.points[i].allFinite()) {
      m.points.push_back(c.points[i]);
      if (has_reflectance) m.reflectance.push_back(std::isfinite(c.intensity[i]) ? c.intensity[i] : 0.f);
    }
  if (m.points.size() < 500)
    throw InputError("machine model '" + path + "' has " + std::to_string(m.points.size()) +
                     " valid points; a model of the machine front needs at least 500");
  const std::string side = sidecar_path(path);
  if (!fs::exists(side)) {
    if (geometry_required)
      throw InputError("machine model '" + path + "': no geometry file '" + side +
                       "' beside it (front_plane, opening_centre, opening_radius, drum_centre, drum_axis); "
                       "write one, or build the model with `crease model`");
    return m;
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(side);
  } catch (const YAML::Exception& e) {
    Diagnostic d;
    d.file = side;
    d.line = e.mark.line + 1;
    d.column = e.mark.column + 1;
    d.message = e.msg;
    throw ConfigError({d});
  }
  SidecarReader r{side, {}};
  if (!root.IsMap()) {
    r.add(root, "", "expected a map of the machine geometry");
    throw ConfigError(r.diags);
  }
  const std::set<std::string> known = {"crease_machine_model", "front_plane", "opening_centre", "opening_radius",
                                       "drum_centre", "drum_axis", "X_WM"};
  for (const auto& kv : root) {
    const std::string k = kv.first.Scalar();
    if (!known.count(k)) r.add(kv.first, k, "unknown key; known: crease_machine_model, front_plane, opening_centre, opening_radius, drum_centre, drum_axis, X_WM");
  }
  if (!root["crease_machine_model"]) r.add(root, "crease_machine_model", "missing (format version, 1)");
  else if (root["crease_machine_model"].Scalar() != "1") r.add(root["crease_machine_model"], "crease_machine_model", "unsupported version '" + root["crease_machine_model"].Scalar() + "' (this crease reads 1)");
  auto plane = r.list(root, "front_plane", 4);
  auto oc = r.list(root, "opening_centre", 3);
  auto dc = r.list(root, "drum_centre", 3);
  auto da = r.list(root, "drum_axis", 3);
  if (!root["opening_radius"]) r.add(root, "opening_radius", "missing");
  else {
    double x = 0;
    if (!YAML::convert<double>::decode(root["opening_radius"], x) || !(x > 0.02 && x < 1.0))
      r.add(root["opening_radius"], "opening_radius", "'" + root["opening_radius"].Scalar() + "' is not a radius in (0.02, 1) m");
    else m.opening_radius_m = x;
  }
  if (const auto xw = root["X_WM"]) {
    if (!xw.IsMap()) r.add(xw, "X_WM", "expected {position: [x, y, z], orientation_xyzw: [x, y, z, w]}");
    else {
      for (const auto& kv : xw)
        if (kv.first.Scalar() != "position" && kv.first.Scalar() != "orientation_xyzw")
          r.add(kv.first, "X_WM." + kv.first.Scalar(), "unknown key; known: position, orientation_xyzw");
      auto p = r.list(xw, "position", 3);
      auto q = r.list(xw, "orientation_xyzw", 4);
      if (p && q) {
        Eigen::Quaterniond qq((*q)[3], (*q)[0], (*q)[1], (*q)[2]);
        if (std::abs(qq.norm() - 1.0) > 1e-3) r.add(xw["orientation_xyzw"], "X_WM.orientation_xyzw", "not a unit quaternion");
        else {
          Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
          X.linear() = qq.normalized().toRotationMatrix();
          X.translation() = Eigen::Vector3d((*p)[0], (*p)[1], (*p)[2]);
          m.X_WM = X;
        }
      }
    }
  }
  if (plane) {
    Eigen::Vector3d n((*plane)[0], (*plane)[1], (*plane)[2]);
    if (n.norm() < 1e-6) r.add(root["front_plane"], "front_plane", "the normal is zero");
    else {
      m.front.offset = (*plane)[3] / n.norm();
      m.front.normal = n.normalized();
    }
  }
  if (oc) m.opening_centre = Eigen::Vector3d((*oc)[0], (*oc)[1], (*oc)[2]);
  if (dc) m.drum_centre = Eigen::Vector3d((*dc)[0], (*dc)[1], (*dc)[2]);
  if (da) {
    Eigen::Vector3d a((*da)[0], (*da)[1], (*da)[2]);
    if (a.norm() < 1e-6) r.add(root["drum_axis"], "drum_axis", "the axis is zero");
    else m.drum_axis = a.normalized();
  }
  if (!r.diags.empty()) throw ConfigError(r.diags);
  if (m.front.normal.dot(m.drum_axis) > -0.5)
    throw ConfigError({Diagnostic{side, 0, 0, "", "", "drum_axis", "the drum axis must point into the machine, against the front normal"}});
  return m;
}

void save_model(const std::string& path, const MachineModel& model) {
  Cloud c;
  c.points = model.points;
  if (!model.reflectance.empty()) {
    if (model.reflectance.size() != model.points.size())
      throw Error("machine model: " + std::to_string(model.reflectance.size()) + " reflectance values for " +
                  std::to_string(model.points.size()) + " points");
    c.intensity = model.reflectance;  // the PCD's intensity field (unsigned 16 bit: rounded)
  }
  c.width = static_cast<std::uint32_t>(c.points.size());
  c.height = 1;
  c.frame_id = "machine";
  fs::create_directories(fs::absolute(path).parent_path());
  io::write_pcd(path, c, true);
  std::ofstream f(sidecar_path(path));
  f << std::setprecision(9);
  f << "# crease machine model geometry, frame M of " << fs::path(path).filename().string() << " (metres)\n";
  f << "crease_machine_model: 1\n";
  f << "front_plane: [" << model.front.normal.x() << ", " << model.front.normal.y() << ", " << model.front.normal.z() << ", "
    << model.front.offset << "]\n";
  f << "opening_centre: " << fmt(model.opening_centre) << "\n";
  f << "opening_radius: " << model.opening_radius_m << "\n";
  f << "drum_centre: " << fmt(model.drum_centre) << "\n";
  f << "drum_axis: " << fmt(model.drum_axis) << "\n";
  if (model.X_WM) {
    const auto q = quaternion_xyzw(model.X_WM->linear());
    f << "X_WM: {position: " << fmt(model.X_WM->translation()) << ", orientation_xyzw: [" << q[0] << ", " << q[1] << ", " << q[2]
      << ", " << q[3] << "]}\n";
  }
  if (!f) throw Error("cannot write " + sidecar_path(path));
}

CloudRays cloud_rays(const Cloud& c) {
  CloudRays r;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.valid(i) && c.points[i].z() > 0.05f) {
      r.rays.emplace_back(c.points[i].x() / c.points[i].z(), c.points[i].y() / c.points[i].z(), 0.f);
      r.pixel.push_back(i);
    }
  if (r.rays.size() < 100) return r;
  std::vector<float> gaps;
  for (std::size_t k = 0; k + 1 < r.rays.size(); k += 37)
    if (r.pixel[k + 1] == r.pixel[k] + 1) gaps.push_back((r.rays[k + 1] - r.rays[k]).norm());
  if (gaps.empty()) return r;
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2), gaps.end());
  r.gap = gaps[gaps.size() / 2];
  return r;
}

// Each capture's rays (x/z, y/z) in a nanoflann tree, as the view check renders the model: the
// simulated and the real PicoFlexx lens distort strongly, so no pinhole projection is assumed.
// Written here: PCL's VoxelGridOcclusionEstimation traces rays from one sensor origin through a
// voxel grid to tell occluded cells; it does not test a point against what another organised
// capture measured along its ray.
std::vector<int> seen_through(const std::vector<Eigen::Vector3f>& points_M, const std::vector<Capture>& captures, double margin_m) {
  std::vector<int> votes(points_M.size(), 0);
  for (const auto& cap : captures) {
    const Cloud& c = cap.cloud;
    if (!c.organized()) throw InputError("free-space carving needs organised captures (got " + std::to_string(c.width) + " x " +
                                         std::to_string(c.height) + ")");
    const CloudRays cr = cloud_rays(c);
    if (cr.gap <= 0) continue;
    const auto& rays = cr.rays;
    const auto& pixel = cr.pixel;
    const float gap = cr.gap;
    PointsAdaptor ad{rays};
    Tree tree(3, ad, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    tree.buildIndex();
    const Eigen::Isometry3f X_CM = cap.X_MC.inverse().cast<float>();
    const int W = static_cast<int>(c.width), H = static_cast<int>(c.height);
    for (std::size_t k = 0; k < points_M.size(); ++k) {
      const Eigen::Vector3f q = X_CM * points_M[k];
      if (q.z() <= 0.05f) continue;
      const Eigen::Vector3f r(q.x() / q.z(), q.y() / q.z(), 0.f);
      std::uint32_t idx = 0;
      float d2 = 0;
      nanoflann::KNNResultSet<float, std::uint32_t> rs(1);
      rs.init(&idx, &d2);
      tree.findNeighbors(rs, r.data(), nanoflann::SearchParams());
      if (d2 > gap * gap) continue;  // outside the image, or over a hole
      const int row = static_cast<int>(pixel[idx] / c.width), col = static_cast<int>(pixel[idx] % c.width);
      const float beyond = q.norm() + static_cast<float>(margin_m);
      bool through = true;
      for (int dr = -1; dr <= 1 && through; ++dr)
        for (int dc = -1; dc <= 1 && through; ++dc) {
          const int rr = row + dr, cc = col + dc;
          if (rr < 0 || cc < 0 || rr >= H || cc >= W) { through = false; break; }
          const std::size_t j = static_cast<std::size_t>(rr) * c.width + static_cast<std::size_t>(cc);
          through = c.valid(j) && c.points[j].norm() > beyond;
        }
      if (through) ++votes[k];
    }
  }
  return votes;
}

FusedCaptures fuse_captures(const std::vector<Capture>& captures, double voxel_m, double carve_m) {
  std::vector<Eigen::Vector3f> all;
  std::vector<ReflectanceSample> samples;
  for (const auto& cap : captures) {
    const Cloud& c = cap.cloud;
    const bool intensity = c.intensity.size() == c.size();
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!c.valid(i)) continue;
      const Eigen::Vector3d p = c.points[i].cast<double>();
      all.push_back((cap.X_MC * p).cast<float>());
      if (intensity && c.intensity[i] > 0)
        samples.push_back({all.back(), (cap.X_MC.linear() * p.normalized()).cast<float>(), static_cast<float>(c.intensity[i] * p.squaredNorm())});
    }
  }
  FusedCaptures f;
  f.points = voxel_downsample(all, voxel_m);
  if (carve_m > 0 && captures.size() > 1) {
    const auto votes = seen_through(f.points, captures, carve_m);
    std::vector<Eigen::Vector3f> kept;
    kept.reserve(f.points.size());
    for (std::size_t k = 0; k < f.points.size(); ++k)
      if (votes[k] == 0) kept.push_back(f.points[k]);
    f.carved = f.points.size() - kept.size();
    f.points = std::move(kept);
  }
  // The reflectance: each model point's median over the captured points nearest to it.
  if (!samples.empty()) f.reflectance = fuse_reflectance(f.points, samples, 0.02, voxel_m);
  return f;
}

}  // namespace crease::machine
