// `crease ros`: ROS 1 tools. `crease ros bag` writes PicoFlexx recordings (PCD/PLY files, folders
// of them, `crease sim` scenes) into a bag as pico_flexx_driver would have recorded them, for the
// `rosbag` sensor and for `rosbag play` into a live pipeline (docs/10-ros.md).
#include <cloud_io.hpp>
#include <crease/error.hpp>
#include <crease/ros1/bag.hpp>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {
const char* kHelp = R"(usage: crease ros bag --output FILE.bag [--topic T] [--camera-info-topic T] [--frame-id F]
                      [--rate HZ] INPUT...

Writes each INPUT cloud (a .pcd/.ply file, a folder of them, or a `crease sim` scene folder) as a
sensor_msgs/PointCloud2 in pico_flexx_driver's layout (x y z noise float32, intensity uint16,
gray uint8; organised; NaN = invalid) on --topic (default /pico_flexx/points), with a
sensor_msgs/CameraInfo of the PicoFlexx lens on --camera-info-topic (default
/pico_flexx/camera_info; "" = none). Frames are stamped 1/--rate apart (default 5 Hz) in
--frame-id (default pico_flexx_optical_frame).
exit codes: 0 ok, 2 usage error, 3 runtime error
)";

std::vector<std::string> clouds_in(const std::string& input) {
  std::vector<std::string> files;
  if (!fs::exists(input)) throw crease::InputError("input '" + input + "' does not exist");
  if (!fs::is_directory(input)) return {input};
  if (fs::exists(fs::path(input) / "cloud.pcd")) return {(fs::path(input) / "cloud.pcd").string()};
  for (const auto& e : fs::directory_iterator(input)) {
    const auto ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".pcd" || ext == ".ply")) files.push_back(e.path().string());
    if (e.is_directory() && fs::exists(e.path() / "cloud.pcd")) files.push_back((e.path() / "cloud.pcd").string());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw crease::InputError("input directory '" + input + "' holds no .pcd or .ply file");
  return files;
}
}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::cout << kHelp;
    return args.empty() ? 2 : 0;
  }
  try {
    if (args[0] != "bag") throw std::invalid_argument("unknown ros command '" + args[0] + "' (crease ros --help)");
    crease::ros1::BagOptions o;
    std::string output;
    std::vector<std::string> inputs;
    for (std::size_t i = 1; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= args.size()) throw std::invalid_argument(a + " needs a value");
        return args[++i];
      };
      if (a == "--output") output = value();
      else if (a == "--topic") o.topic = value();
      else if (a == "--camera-info-topic") o.camera_info_topic = value();
      else if (a == "--frame-id") o.frame_id = value();
      else if (a == "--rate") o.rate_hz = std::stod(value());
      else if (a == "--help" || a == "-h") { std::cout << kHelp; return 0; }
      else if (a.rfind("--", 0) == 0) throw std::invalid_argument("unknown option " + a + " (crease ros --help)");
      else inputs.push_back(a);
    }
    if (output.empty()) throw std::invalid_argument("--output FILE.bag is required");
    if (inputs.empty()) throw std::invalid_argument("no INPUT cloud given");
    std::vector<crease::Cloud> clouds;
    for (const auto& in : inputs)
      for (const auto& f : clouds_in(in)) clouds.push_back(crease::io::read_cloud(f));
    crease::ros1::write_bag(output, clouds, crease::ros1::picoflexx_camera(), o);
    std::cout << "wrote " << clouds.size() << " frames on " << o.topic << " to " << output << "\n";
    return 0;
  } catch (const std::invalid_argument& e) {
    std::cerr << "crease ros: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "crease ros: error: " << e.what() << "\n";
    return 3;
  }
}
