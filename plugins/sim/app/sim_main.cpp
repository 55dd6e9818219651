// crease sim: generate simulated scenes and save them as datasets (cloud.pcd in the real
// driver's format + ground truth), optionally next to a real recording for comparison.
#include <crease/error.hpp>
#include <crease/perception/debug_image.hpp>
#include <crease/picoflexx/simulated.hpp>
#include <crease/sim/scene.hpp>

#include <cloud_io.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

const char* kUsage =
    "usage: crease sim [options]\n"
    "  --scene KIND                  bin (default), bin_over_rim, bin_flat, drum or drum_empty\n"
    "  --cloth K[,K...]              cloth kinds: towel, small_towel, shirt, jeans, sweater (default towel)\n"
    "  --stiffness default|soft|stiff\n"
    "  --seed N                      first seed (default 7)\n"
    "  --count N                     scenes seed, seed+1, ... (default 1); N > 1 writes one folder each\n"
    "  --mode USE_CASE               PicoFlexx use case (default MODE_9_5FPS_2000)\n"
    "  --output DIR                  where to write (required)\n"
    "  --binary                      binary PCD (default ascii, as the recordings)\n"
    "  --compare-real PCD            also write DIR/sim_vs_real.png: this scene next to a recording\n"
    "  --lower M                     machine scenes: the camera M metres lower (world z), turned to look at\n"
    "                                the point of the front its optical axis met (a model capture from below\n"
    "                                the door ring's lower lip)\n"
    "Writes per scene: cloud.pcd (224x171, x y z noise intensity gray, optical frame), truth.json\n"
    "(scene id, camera/bin/machine poses, drum centre), cloth_<i>.ply, static.ply, depth.png.\n";

// Height above the far (floor) level of a view, for pictures: 95th percentile depth minus depth.
std::vector<float> relief(const crease::Cloud& c) {
  std::vector<float> z;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.valid(i)) z.push_back(c.points[i].z());
  std::vector<float> out(c.size(), std::numeric_limits<float>::quiet_NaN());
  if (z.empty()) return out;
  std::nth_element(z.begin(), z.begin() + static_cast<long>(z.size() * 95 / 100), z.end());
  const float floor = z[z.size() * 95 / 100];
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.valid(i)) out[i] = std::max(0.f, floor - c.points[i].z());
  return out;
}

// Range from the camera (m), for machine scenes: a hanging cloth stands out by its nearness.
std::vector<float> range(const crease::Cloud& c) {
  std::vector<float> out(c.size(), std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.valid(i)) out[i] = c.points[i].norm();
  return out;
}

cv::Mat labelled(cv::Mat img, const std::string& text) {
  cv::putText(img, text, {8, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(255, 255, 255), 2);
  return img;
}

// A wrong command line: exit 2, as every crease command.
struct UsageError : crease::Error {
  using Error::Error;
};

std::uint64_t whole(const std::string& opt, const std::string& v, std::uint64_t min) {
  std::uint64_t x = 0;
  std::size_t used = 0;
  try {
    if (!v.empty() && v[0] != '-') x = std::stoull(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (v.empty() || used != v.size() || x < min)
    throw UsageError(opt + " needs a whole number >= " + std::to_string(min) + ", got '" + v + "'");
  return x;
}

double number(const std::string& opt, const std::string& v, double min, double max) {
  double x = 0;
  std::size_t used = 0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (v.empty() || used != v.size() || !(x >= min && x <= max))
    throw UsageError(opt + " needs a number within " + std::to_string(min) + " .. " + std::to_string(max) + ", got '" + v + "'");
  return x;
}

int run(int argc, char** argv) {
  double lower = 0;
  std::string scene = "bin", cloths = "towel", stiffness = "default", mode = "MODE_9_5FPS_2000", output, compare;
  std::uint64_t seed = 7;
  int count = 1;
  bool binary = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw UsageError("option " + a + " needs a value\n" + kUsage);
      return argv[++i];
    };
    if (a == "--help" || a == "-h") { std::cout << kUsage; return 0; }
    else if (a == "--scene") scene = value();
    else if (a == "--cloth") cloths = value();
    else if (a == "--stiffness") stiffness = value();
    else if (a == "--seed") seed = whole("--seed", value(), 0);
    else if (a == "--count") count = static_cast<int>(std::min<std::uint64_t>(whole("--count", value(), 1), 100000));
    else if (a == "--mode") mode = value();
    else if (a == "--output") output = value();
    else if (a == "--binary") binary = true;
    else if (a == "--compare-real") compare = value();
    else if (a == "--lower") lower = number("--lower", value(), 0.0, 1.0);
    else throw UsageError("unknown option '" + a + "'\n" + kUsage);
  }
  if (output.empty()) throw UsageError(std::string("--output is required\n") + kUsage);
  crease::sim::SceneSpec spec;
  spec.cloths.clear();
  try {  // names from the command line: a wrong one is a usage error
    spec.kind = crease::sim::scene_kind_from_name(scene);
    std::stringstream ss(cloths);
    for (std::string c; std::getline(ss, c, ',');) {
      crease::sim::cloth_kind(c, stiffness);
      spec.cloths.push_back(c);
    }
    crease::picoflexx::use_case(mode);
  } catch (const crease::Error& e) {
    throw UsageError(e.what());
  }
  if (spec.cloths.empty()) throw UsageError("--cloth needs at least one cloth kind");
  spec.stiffness = stiffness;
  if (lower > 0 && crease::sim::is_bin_scene(spec.kind)) throw UsageError("--lower is for machine scenes (drum, drum_empty)");
  const crease::picoflexx::Sensor sensor({}, {}, crease::picoflexx::use_case(mode));
  for (int k = 0; k < count; ++k) {
    spec.seed = seed + static_cast<std::uint64_t>(k);
    const std::string dir = count == 1 ? output : output + "/" + std::string(crease::sim::scene_kind_name(spec.kind)) + "_" + std::to_string(spec.seed);
    const auto t0 = std::chrono::steady_clock::now();
    auto world = crease::sim::World::generate(spec);
    const auto t1 = std::chrono::steady_clock::now();
    const auto meshes = world->meshes();
    crease::sim::Truth truth = world->truth();
    if (lower > 0) truth.X_WC = crease::sim::lowered_camera(truth, lower);
    crease::Cloud cloud = crease::picoflexx::render_world(sensor, meshes, truth.X_WC, spec.id(), spec.seed);
    const auto t2 = std::chrono::steady_clock::now();
    std::filesystem::create_directories(dir);
    crease::io::write_pcd(dir + "/cloud.pcd", cloud, binary);
    std::vector<crease::sim::Mesh> statics;
    for (const auto& m : meshes)
      if (m.name.rfind("cloth_", 0) != 0) statics.push_back(m);
    crease::sim::save_truth(dir, truth, statics);
    crease::vis::save_png(dir + "/depth.png", crease::vis::depth_image(cloud));
    if (!compare.empty()) {
      const crease::Cloud real = crease::io::read_cloud(compare);
      // Bins: relief above the floor (0-15 cm); machines: range from the camera (0.2-0.9 m), one scale for both.
      const bool machine = !crease::sim::is_bin_scene(spec.kind);
      auto picture = [&](const crease::Cloud& c) {
        return machine ? crease::vis::field_image(c, range(c), 0.2f, 0.9f) : crease::vis::field_image(c, relief(c), 0.0f, 0.15f);
      };
      const std::string what = machine ? " (range 0.2-0.9 m)" : " (relief 0-15 cm)";
      cv::Mat a = labelled(picture(cloud), "simulated " + spec.id() + what);
      cv::Mat b = labelled(picture(real), "real " + std::filesystem::path(compare).filename().string() + what);
      if (b.rows != a.rows) cv::resize(b, b, {b.cols * a.rows / b.rows, a.rows});
      cv::Mat both;
      cv::hconcat(a, b, both);
      crease::vis::save_png(dir + "/sim_vs_real.png", both);
    }
    std::printf("[%d/%d] %s: generated in %.2f s (%d drop%s), rendered in %.3f s, %zu/%zu valid points -> %s\n", k + 1, count,
                spec.id().c_str(), std::chrono::duration<double>(t1 - t0).count(), truth.generation_attempts,
                truth.generation_attempts == 1 ? "" : "s", std::chrono::duration<double>(t2 - t1).count(),
                cloud.count_valid(), cloud.size(), dir.c_str());
    std::fflush(stdout);
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "crease sim: " << e.what() << "\n";
    return 2;
  } catch (const crease::InputError& e) {
    std::cerr << "crease sim: input error: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "crease sim: error: " << e.what() << "\n";
    return 3;
  }
}
