// Writes the fuzzers' seed corpora: small clouds in every encoding the readers take (written by
// PCL's own writers, so the seeds are what other tools produce), the test descriptors, the Baxter
// description and the controller. Nothing from the real recordings.
//   crease_fuzz_seeds OUTDIR   ->  OUTDIR/{pcd,ply,descriptor,robot,controller}/...
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace fs = std::filesystem;

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
void put(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

template <typename PointT>
pcl::PointCloud<PointT> grid(int w, int h) {
  pcl::PointCloud<PointT> c(w, h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      auto& p = c.at(u, v);
      p.x = 0.01f * u;
      p.y = 0.01f * v;
      p.z = 0.5f + 0.02f * std::sin(u + v);
      if ((u + v) % 5 == 0) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
    }
  c.is_dense = false;
  return c;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: crease_fuzz_seeds OUTDIR\n";
    return 2;
  }
  const fs::path out = argv[1];
  for (const char* d : {"pcd", "ply", "descriptor", "robot", "controller"}) fs::create_directories(out / d);
  // PCD: PCL's writer in its three encodings, xyz (16-byte points: a '_' padding field) and
  // xyz + intensity; and the PicoFlexx driver's header as the recordings have it.
  pcl::PCDWriter pcd;
  const auto xyz = grid<pcl::PointXYZ>(6, 4);
  const auto xyzi = grid<pcl::PointXYZI>(5, 3);
  pcd.writeASCII((out / "pcd/xyz_ascii.pcd").string(), xyz);
  pcd.writeBinary((out / "pcd/xyz_binary.pcd").string(), xyz);
  pcd.writeBinaryCompressed((out / "pcd/xyz_compressed.pcd").string(), xyz);
  pcd.writeASCII((out / "pcd/xyzi_ascii.pcd").string(), xyzi);
  pcd.writeBinary((out / "pcd/xyzi_binary.pcd").string(), xyzi);
  pcd.writeBinaryCompressed((out / "pcd/xyzi_compressed.pcd").string(), xyzi);
  std::ostringstream pico;
  pico << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z noise intensity gray\nSIZE 4 4 4 4 2 1\n"
          "TYPE F F F F U U\nCOUNT 1 1 1 1 1 1\nWIDTH 4\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 8\nDATA ascii\n";
  for (int i = 0; i < 8; ++i)
    pico << (i == 3 ? std::string("nan nan nan") : std::to_string(0.01 * i) + " " + std::to_string(0.02 * i) + " 0.5") << " 0.001 "
         << 90 + i << " " << 20 + i << "\n";
  put(out / "pcd/picoflexx_ascii.pcd", pico.str());
  // PLY: PCL's writer (ascii, binary; organised clouds carry obj_info num_cols/num_rows and a
  // range_grid element), and a big-endian file with a face element before the vertices.
  pcl::PLYWriter ply;
  ply.write((out / "ply/xyz_ascii.ply").string(), xyz, false, false);
  ply.write((out / "ply/xyz_binary.ply").string(), xyz, true, false);
  ply.write((out / "ply/xyzi_binary.ply").string(), xyzi, true, false);
  std::string be = "ply\nformat binary_big_endian 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
                   "element vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  be += std::string("\x03\x00\x00\x00\x00\x00\x00\x00\x01\x00\x00\x00\x02", 13);
  const float v[6] = {0.1f, 0.2f, 0.5f, 0.3f, 0.4f, 0.6f};
  for (float f : v) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    for (int k = 3; k >= 0; --k) be += static_cast<char>((u >> (8 * k)) & 0xff);
  }
  put(out / "ply/big_endian_face_first.ply", be);
  // Descriptors: every test fixture alone, and one that includes the second part.
  const fs::path fixtures = fs::path(CREASE_SOURCE_DIR) / "tests/fixtures/pipelines";
  for (const auto& e : fs::directory_iterator(fixtures))
    if (e.path().extension() == ".yaml") put(out / "descriptor" / e.path().filename(), slurp(e.path()));
  put(out / "descriptor/with_include.yaml",
      "crease: 1\nname: inc\nsource: {plugin: probe_source, params: {frames: 2}}\nstages:\n"
      "  - {id: first, plugin: probe, params: {label: one, gain: 2}}\n  - include: part.yaml\n    params: {second: {gain: 3}}\n"
      "outputs: {}\n---8<---\nstages:\n  - id: second\n    plugin: probe\n    params: {label: two, mode: b, repeat: 2}\n"
      "    inputs: {cloud: source.cloud}\n  - {id: plane, plugin: plane_maker}\n");
  put(out / "robot/baxter.yaml", slurp(fs::path(CREASE_SOURCE_DIR) / "robots/baxter/baxter.yaml"));
  put(out / "controller/task_priority.yaml", slurp(fs::path(CREASE_SOURCE_DIR) / "plugins/planners/grasp_waypoints/task_priority.yaml"));
  std::cout << "wrote seeds to " << out.string() << "\n";
  return 0;
}
