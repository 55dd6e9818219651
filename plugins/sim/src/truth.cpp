// Dataset IO for simulated scenes: truth.json (scene id, poses, geometry) and one ASCII PLY per
// cloth with float-exact node positions, so a saved scene can be judged again later.
#include <crease/error.hpp>
#include <crease/sim/scene.hpp>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace crease::sim {
namespace {
using nlohmann::json;

json pose_json(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.rotation());
  return {{"position", {X.translation().x(), X.translation().y(), X.translation().z()}},
          {"quaternion_xyzw", {q.x(), q.y(), q.z(), q.w()}}};
}
Eigen::Isometry3d pose_from(const json& j) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const auto& p = j.at("position");
  const auto& q = j.at("quaternion_xyzw");
  X.linear() = Eigen::Quaterniond(q.at(3).get<double>(), q.at(0).get<double>(), q.at(1).get<double>(), q.at(2).get<double>())
                   .normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>());
  return X;
}
json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d vec_from(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

void write_mesh_ply(const std::string& path, const std::vector<Eigen::Vector3d>& v, const std::vector<Eigen::Vector3i>& f) {
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (!out) throw Error("cannot write " + path);
  std::fprintf(out, "ply\nformat ascii 1.0\ncomment crease simulated mesh, world frame (m)\nelement vertex %zu\n"
                    "property float x\nproperty float y\nproperty float z\nelement face %zu\n"
                    "property list uchar int vertex_indices\nend_header\n", v.size(), f.size());
  // %.9g round-trips a float: Bullet's node positions are single precision.
  for (const auto& p : v) std::fprintf(out, "%.9g %.9g %.9g\n", static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  for (const auto& t : f) std::fprintf(out, "3 %d %d %d\n", t[0], t[1], t[2]);
  if (std::fclose(out) != 0) throw Error("cannot write " + path);
}

void read_mesh_ply(const std::string& path, std::vector<Eigen::Vector3d>& v, std::vector<Eigen::Vector3i>& f) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open " + path);
  std::string line;
  std::size_t nv = 0, nf = 0;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream ss(line);
    std::string a, b;
    ss >> a >> b;
    if (a == "element" && b == "vertex") ss >> nv;
    if (a == "element" && b == "face") ss >> nf;
  }
  if (line != "end_header" || nv == 0) throw InputError(path + ": not a crease mesh PLY (no header or no vertices)");
  v.resize(nv);
  for (auto& p : v)
    if (!(in >> p.x() >> p.y() >> p.z())) throw InputError(path + ": truncated vertex list");
  f.resize(nf);
  for (auto& t : f) {
    int k = 0;
    if (!(in >> k >> t[0] >> t[1] >> t[2]) || k != 3) throw InputError(path + ": bad face list");
  }
}
}  // namespace

void save_truth(const std::string& directory, const Truth& t, const std::vector<Mesh>& static_meshes) {
  std::filesystem::create_directories(directory);
  json j;
  j["scene_id"] = t.spec.id();
  j["frame"] = "world: z up, ground at z = 0, metres";
  j["camera_optical_frame_in_world"] = pose_json(t.X_WC);
  j["reference_plane"] = {{"normal", vec(t.reference_plane.normal)}, {"offset", t.reference_plane.offset}};
  if (t.bin) {
    const auto& b = *t.bin;
    j["bin"] = {{"pose", pose_json(b.X_WB)}, {"inner_length_m", b.inner_length_m}, {"inner_width_m", b.inner_width_m},
                {"height_m", b.height_m}, {"wall_m", b.wall_m}, {"floor_top_z", b.floor_top_z}, {"rim_z", b.rim_z}};
  }
  if (t.machine) {
    const auto& m = *t.machine;
    j["machine"] = {{"pose", pose_json(m.X_WM)}, {"opening_centre", vec(m.opening_centre_W)}, {"drum_centre", vec(m.drum_centre_W)},
                    {"front_normal", vec(m.front_normal_W)}, {"opening_radius_m", m.opening_radius_m},
                    {"drum_radius_m", m.drum_radius_m}, {"drum_depth_m", m.drum_depth_m}, {"panel_thickness_m", m.panel_thickness_m}};
  }
  if (!t.hanging.empty()) j["hanging"] = t.hanging;  // rope or sheet (a generated hanging scene)
  j["cloths"] = json::array();
  for (std::size_t i = 0; i < t.cloth_nodes.size(); ++i) {
    const std::string file = "cloth_" + std::to_string(i) + ".ply";
    write_mesh_ply(directory + "/" + file, t.cloth_nodes[i], t.cloth_triangles[i]);
    j["cloths"].push_back({{"kind", t.cloth_names[i]}, {"mesh", file}, {"nodes", t.cloth_nodes[i].size()}});
  }
  Mesh all;
  for (const auto& m : static_meshes) {
    const int base = static_cast<int>(all.vertices.size());
    all.vertices.insert(all.vertices.end(), m.vertices.begin(), m.vertices.end());
    for (const auto& f : m.triangles) all.triangles.push_back(f + Eigen::Vector3i::Constant(base));
  }
  if (!all.vertices.empty()) {
    write_mesh_ply(directory + "/static.ply", all.vertices, all.triangles);
    j["static_mesh"] = "static.ply";
  }
  j["generation"] = {{"attempts", t.generation_attempts}, {"wall_s", t.generation_wall_s}};
  std::ofstream out(directory + "/truth.json");
  out << j.dump(2) << "\n";
  if (!out) throw Error("cannot write " + directory + "/truth.json");
}

Truth load_truth(const std::string& directory) {
  const std::string path = directory + "/truth.json";
  std::ifstream in(path);
  if (!in) throw InputError("cannot open " + path + " (a simulated scene folder has truth.json)");
  json j;
  try {
    in >> j;
    Truth t;
    t.spec = SceneSpec::parse(j.at("scene_id").get<std::string>());
    t.X_WC = pose_from(j.at("camera_optical_frame_in_world"));
    t.reference_plane.normal = vec_from(j.at("reference_plane").at("normal"));
    t.reference_plane.offset = j.at("reference_plane").at("offset").get<double>();
    if (j.contains("bin")) {
      BinGeometry b;
      const auto& jb = j.at("bin");
      b.X_WB = pose_from(jb.at("pose"));
      b.inner_length_m = jb.at("inner_length_m");
      b.inner_width_m = jb.at("inner_width_m");
      b.height_m = jb.at("height_m");
      b.wall_m = jb.at("wall_m");
      b.floor_top_z = jb.at("floor_top_z");
      b.rim_z = jb.at("rim_z");
      t.bin = b;
    }
    if (j.contains("machine")) {
      MachineGeometry m;
      const auto& jm = j.at("machine");
      m.X_WM = pose_from(jm.at("pose"));
      m.opening_centre_W = vec_from(jm.at("opening_centre"));
      m.drum_centre_W = vec_from(jm.at("drum_centre"));
      m.front_normal_W = vec_from(jm.at("front_normal"));
      m.opening_radius_m = jm.at("opening_radius_m");
      m.drum_radius_m = jm.at("drum_radius_m");
      m.drum_depth_m = jm.at("drum_depth_m");
      m.panel_thickness_m = jm.at("panel_thickness_m");
      t.machine = m;
    }
    t.hanging = j.value("hanging", std::string());
    for (const auto& c : j.at("cloths")) {
      t.cloth_names.push_back(c.at("kind").get<std::string>());
      t.cloth_nodes.emplace_back();
      t.cloth_triangles.emplace_back();
      read_mesh_ply(directory + "/" + c.at("mesh").get<std::string>(), t.cloth_nodes.back(), t.cloth_triangles.back());
    }
    return t;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": " + e.what());
  }
}

}  // namespace crease::sim
