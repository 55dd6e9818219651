// crease model: fuses N captures of an empty machine front (door open, no cloth) into the
// machine model P_O that `drum_registration` registers, with its geometry beside it.
//
// - `crease sim` datasets (folders with cloud.pcd + truth.json): each capture's camera pose is
//   known, so the points are put straight into the machine frame M and the geometry comes from
//   the truth (opening, drum, X_WM).
// - Plain recordings (.pcd/.ply): M is the first capture's camera frame; every other capture is
//   registered onto it (global step + ICP). The geometry must be given in that frame with
//   --front-plane, --opening-centre, --opening-radius, --drum-centre and --drum-axis; without
//   them only the points are written, and drum_registration refuses the model until a
//   <model>.yaml is written by hand (docs/05-recover-a-hanging-cloth.md).
// - Captures that carry intensity also give the model its reflectance (machine/model.hpp).
#include <cloud_io.hpp>
#include <crease/error.hpp>
#include <crease/machine/registration.hpp>
#include <crease/sim/scene.hpp>

#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

namespace fs = std::filesystem;
using namespace crease;

namespace {
const char* kUsage =
    "usage: crease model --output MODEL.pcd [--voxel M] [--carve M] [geometry options] INPUT...\n"
    "  INPUT                 captures of the empty machine: `crease sim --scene drum_empty` dataset folders\n"
    "                        (or a folder of them), or .pcd/.ply recordings (a folder of them)\n"
    "  --output MODEL.pcd    the fused model; its geometry goes to MODEL.yaml\n"
    "  --voxel M             fused point spacing (default 0.004 m)\n"
    "  --carve M             drop fused points another capture saw more than M past (mixed pixels at the door\n"
    "                        ring's edges, in the air); default 0.01 m, 0 = keep every point\n"
    "  recordings only, in the first capture's camera frame (m):\n"
    "  --front-plane nx,ny,nz,d  --opening-centre x,y,z  --opening-radius r  --drum-centre x,y,z  --drum-axis x,y,z\n"
    "exit: 0 written, 2 usage error, 3 unreadable input or failed registration\n";

struct Usage : Error {
  using Error::Error;
};

std::vector<double> numbers(const std::string& opt, const std::string& text, std::size_t n) {
  std::vector<double> v;
  std::stringstream ss(text);
  for (std::string t; std::getline(ss, t, ',');) {
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != t.size() || !std::isfinite(x)) throw Usage(opt + ": '" + t + "' is not a number");
    v.push_back(x);
  }
  if (v.size() != n) throw Usage(opt + " needs " + std::to_string(n) + " comma-separated numbers, got '" + text + "'");
  return v;
}

// Expands folders: a dataset folder, a folder of datasets, or a folder of recordings.
std::vector<fs::path> expand(const std::vector<std::string>& inputs) {
  std::vector<fs::path> out;
  for (const auto& in : inputs) {
    const fs::path p(in);
    if (!fs::exists(p)) throw InputError("crease model: input '" + in + "' does not exist");
    if (fs::is_directory(p) && fs::exists(p / "cloud.pcd")) { out.push_back(p); continue; }
    if (fs::is_directory(p)) {
      std::vector<fs::path> sub;
      for (const auto& e : fs::directory_iterator(p)) {
        const auto ext = e.path().extension().string();
        if (e.is_directory() && fs::exists(e.path() / "cloud.pcd")) sub.push_back(e.path());
        else if (e.is_regular_file() && (ext == ".pcd" || ext == ".ply")) sub.push_back(e.path());
      }
      std::sort(sub.begin(), sub.end());
      if (sub.empty()) throw InputError("crease model: folder '" + in + "' holds no capture (.pcd/.ply or dataset folder)");
      out.insert(out.end(), sub.begin(), sub.end());
      continue;
    }
    out.push_back(p);
  }
  return out;
}

int run(int argc, char** argv) {
  std::string output;
  double voxel = 0.004, carve = 0.01;
  std::vector<std::string> inputs;
  std::map<std::string, std::string> geometry;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw Usage("option " + a + " needs a value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") { std::cout << kUsage; return 0; }
    else if (a == "--output") output = value();
    else if (a == "--voxel") voxel = numbers(a, value(), 1)[0];
    else if (a == "--carve") carve = numbers(a, value(), 1)[0];
    else if (a == "--front-plane" || a == "--opening-centre" || a == "--opening-radius" || a == "--drum-centre" || a == "--drum-axis")
      geometry[a] = value();
    else if (a.rfind("--", 0) == 0) throw Usage("unknown option '" + a + "'");
    else inputs.push_back(a);
  }
  if (output.empty()) throw Usage("--output MODEL.pcd is required");
  if (inputs.empty()) throw Usage("give at least one capture of the empty machine");
  if (!(voxel >= 0.001 && voxel <= 0.05)) throw Usage("--voxel must be within 0.001 .. 0.05 m");
  if (!(carve == 0 || (carve >= 0.002 && carve <= 0.2))) throw Usage("--carve must be 0 (off) or within 0.002 .. 0.2 m");
  const auto captures = expand(inputs);
  machine::MachineModel model;
  std::vector<machine::Capture> views;  // every capture with its camera in M
  const bool datasets = fs::is_directory(captures.front());
  if (datasets) {
    std::optional<sim::MachineGeometry> geom;
    for (const auto& dir : captures) {
      if (!fs::is_directory(dir)) throw Usage("do not mix dataset folders and recordings ('" + dir.string() + "')");
      const sim::Truth t = sim::load_truth(dir.string());
      if (!t.machine) throw InputError("crease model: '" + dir.string() + "' is not a machine scene (" + t.spec.id() + ")");
      if (t.spec.kind != sim::SceneKind::drum_empty)
        throw InputError("crease model: '" + dir.string() + "' has cloth in it (" + t.spec.id() + "); the model is of the empty machine");
      geom = *t.machine;
      const Cloud c = io::read_cloud((dir / "cloud.pcd").string());
      views.push_back({c, t.machine->X_WM.inverse() * t.X_WC});
      std::cerr << "  " << dir.filename().string() << ": " << c.count_valid() << " points\n";
    }
    const Eigen::Isometry3d X_MW = geom->X_WM.inverse();
    model.front.normal = X_MW.linear() * geom->front_normal_W;
    model.front.offset = -model.front.normal.dot(X_MW * geom->opening_centre_W);
    model.opening_centre = X_MW * geom->opening_centre_W;
    model.opening_radius_m = geom->opening_radius_m;
    model.drum_centre = X_MW * geom->drum_centre_W;
    model.drum_axis = -model.front.normal;
    model.X_WM = geom->X_WM;
  } else {
    const Cloud first = io::read_cloud(captures.front().string());
    views.push_back({first, Eigen::Isometry3d::Identity()});
    if (captures.size() > 1) {
      machine::MachineModel ref;
      for (std::size_t i = 0; i < first.size(); ++i)
        if (first.valid(i)) ref.points.push_back(first.points[i]);
      ref.path = captures.front().string();
      ref.front.normal = -Eigen::Vector3d::UnitZ();  // the camera looks along +z at the front
      ref.opening_centre = Eigen::Vector3d(0, 0, 1);
      machine::Registrar reg(ref, machine::RegistrationParams{});
      for (std::size_t k = 1; k < captures.size(); ++k) {
        const Cloud c = io::read_cloud(captures[k].string());
        auto r = reg.cold(c);
        if (!r.ok) throw InputError("crease model: '" + captures[k].string() + "' does not register onto the first capture: " + r.reason);
        views.push_back({c, r.X_CM.inverse()});
        std::cerr << "  " << captures[k].filename().string() << ": registered, fitness " << r.fitness << "\n";
      }
    }
    if (geometry.size() == 5) {
      const auto fp = numbers("--front-plane", geometry["--front-plane"], 4);
      model.front.normal = Eigen::Vector3d(fp[0], fp[1], fp[2]).normalized();
      model.front.offset = fp[3] / Eigen::Vector3d(fp[0], fp[1], fp[2]).norm();
      auto v3 = [&](const char* k) { auto v = numbers(k, geometry[k], 3); return Eigen::Vector3d(v[0], v[1], v[2]); };
      model.opening_centre = v3("--opening-centre");
      model.opening_radius_m = numbers("--opening-radius", geometry["--opening-radius"], 1)[0];
      model.drum_centre = v3("--drum-centre");
      model.drum_axis = v3("--drum-axis").normalized();
    } else if (!geometry.empty()) {
      throw Usage("give all five geometry options or none");
    }
  }
  // Fused, then carved: a capture that saw past a fused point shows it is not a surface. Without
  // the carving the sim machine's model kept a skirt of mixed pixels under the door ring's lower
  // lip, 1.5-5 cm proud of the panel and down to 4.5 cm below the ring, where the loop's drapes
  // over the lip lie: the difference map took them for the machine (docs/05, section 9).
  auto fused = machine::fuse_captures(views, voxel, carve);
  if (carve > 0 && views.size() > 1)
    std::cerr << "  carved " << fused.carved << " of " << fused.points.size() + fused.carved
              << " fused points: another capture saw more than " << carve << " m past them\n";
  model.points = std::move(fused.points);
  model.reflectance = std::move(fused.reflectance);
  model.path = output;
  machine::save_model(output, model);
  if (!datasets && geometry.size() != 5) {
    fs::remove(machine::sidecar_path(output));
    std::cerr << "crease model: wrote " << output << " (" << model.points.size() << " points) WITHOUT geometry: write "
              << machine::sidecar_path(output) << " (see docs/05-recover-a-hanging-cloth.md) before drum_registration can use it\n";
  } else {
    std::cerr << "crease model: wrote " << output << " (" << model.points.size() << " points from " << captures.size()
              << " captures) and " << machine::sidecar_path(output) << "\n";
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const Usage& e) {
    std::cerr << "crease model: " << e.what() << "\n" << kUsage;
    return 2;
  } catch (const ConfigError& e) {
    std::cerr << "crease model: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "crease model: error: " << e.what() << "\n";
    return 3;
  }
}
