#include "cloud_io.hpp"

#include <crease/error.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

namespace crease::io {
namespace fs = std::filesystem;

namespace {
float read_as_float(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: return static_cast<float>(*reinterpret_cast<const std::int8_t*>(p));
    case pcl::PCLPointField::UINT8: return static_cast<float>(*p);
    case pcl::PCLPointField::INT16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::UINT16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return static_cast<float>(v); }
    case pcl::PCLPointField::UINT32: { std::uint32_t v; std::memcpy(&v, p, 4); return static_cast<float>(v); }
    case pcl::PCLPointField::FLOAT32: { float v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT64: { double v; std::memcpy(&v, p, 8); return static_cast<float>(v); }
    default: return std::numeric_limits<float>::quiet_NaN();
  }
}
const pcl::PCLPointField* field(const pcl::PCLPointCloud2& c, const std::string& name) {
  for (const auto& f : c.fields)
    if (f.name == name) return &f;
  return nullptr;
}
// PCL 1.12's PCD reader can crash on a file whose header is garbage, so the header is checked
// here first: every required keyword must appear before DATA. Returns "" or what is missing.
std::string check_pcd_header(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::string line;
  std::vector<std::string> seen;
  for (int n = 0; n < 64 && std::getline(f, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    std::string key = line.substr(0, line.find(' '));
    seen.push_back(key);
    if (key == "DATA") break;
  }
  for (const char* k : {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS", "DATA"})
    if (std::find(seen.begin(), seen.end(), k) == seen.end()) return std::string("its header has no ") + k + " line";
  return "";
}
std::string check_ply_header(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::string line;
  std::getline(f, line);
  if (line.rfind("ply", 0) != 0) return "it does not start with 'ply'";
  return "";
}
}  // namespace

Cloud read_cloud(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError("cannot read point cloud '" + path + "': no such file");
  if (fs::is_directory(path, ec)) throw InputError("cannot read point cloud '" + path + "': it is a directory");
  if (fs::file_size(path, ec) == 0) throw InputError("cannot read point cloud '" + path + "': the file is empty");
  auto ext = fs::path(path).extension().string();
  for (auto& ch : ext) ch = static_cast<char>(std::tolower(ch));
  if (ext == ".pcd" || ext == ".ply") {
    std::string bad = ext == ".pcd" ? check_pcd_header(path) : check_ply_header(path);
    if (!bad.empty()) throw InputError("cannot read point cloud '" + path + "': not a valid " + ext.substr(1) + " file: " + bad);
  }
  pcl::PCLPointCloud2 blob;
  // PCL reports its own parse errors on the console; we turn its return code into an exception,
  // so silence the console and say what failed ourselves.
  auto level = pcl::console::getVerbosityLevel();
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  int rc = -1;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  try {
    if (ext == ".pcd") {
      pcl::PCDReader r;
      pcl::PCLPointCloud2 header;
      int version = 0, data_type = 0;
      unsigned int data_idx = 0;
      rc = r.readHeader(path, header, origin, orientation, version, data_type, data_idx);
      if (rc == 0) rc = r.read(path, blob, origin, orientation, version);
    } else if (ext == ".ply") {
      pcl::PLYReader r;
      int version = 0;
      rc = r.read(path, blob, origin, orientation, version);
    } else {
      pcl::console::setVerbosityLevel(level);
      throw InputError("cannot read point cloud '" + path + "': unknown extension '" + ext + "' (expected .pcd or .ply)");
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    pcl::console::setVerbosityLevel(level);
    throw InputError("cannot read point cloud '" + path + "': " + e.what());
  }
  pcl::console::setVerbosityLevel(level);
  if (rc < 0) throw InputError("cannot read point cloud '" + path + "': not a valid " + ext.substr(1) + " file (PCL reader code " + std::to_string(rc) + ")");
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (n == 0) throw InputError("point cloud '" + path + "' has no points");
  if (blob.data.size() < n * blob.point_step)
    throw InputError("point cloud '" + path + "' is truncated: header declares " + std::to_string(n) + " points, data holds " +
                     std::to_string(blob.point_step ? blob.data.size() / blob.point_step : 0));
  const auto *fx = field(blob, "x"), *fy = field(blob, "y"), *fz = field(blob, "z");
  if (!fx || !fy || !fz) throw InputError("point cloud '" + path + "' has no x, y, z fields");
  Cloud c;
  c.width = blob.width;
  c.height = blob.height;
  c.origin = path;
  c.frame_id = blob.header.frame_id.empty() ? "pico_flexx_optical_frame" : blob.header.frame_id;
  c.stamp_s = static_cast<double>(blob.header.stamp) * 1e-6;
  c.points.resize(n);
  const auto *fn = field(blob, "noise"), *fi = field(blob, "intensity"), *fg = field(blob, "gray");
  if (fn) c.noise.resize(n);
  if (fi) c.intensity.resize(n);
  if (fg) c.gray.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = blob.data.data() + i * blob.point_step;
    c.points[i] = {read_as_float(p + fx->offset, fx->datatype), read_as_float(p + fy->offset, fy->datatype),
                   read_as_float(p + fz->offset, fz->datatype)};
    // A point with any non-finite coordinate is invalid: normalise to all-NaN.
    if (!std::isfinite(c.points[i].x()) || !std::isfinite(c.points[i].y()) || !std::isfinite(c.points[i].z()))
      c.points[i].setConstant(std::numeric_limits<float>::quiet_NaN());
    if (fn) c.noise[i] = read_as_float(p + fn->offset, fn->datatype);
    if (fi) c.intensity[i] = read_as_float(p + fi->offset, fi->datatype);
    if (fg) c.gray[i] = read_as_float(p + fg->offset, fg->datatype);
  }
  c.check();
  return c;
}

void write_pcd(const std::string& path, const Cloud& c, bool binary) {
  pcl::PCLPointCloud2 blob;
  blob.width = c.width;
  blob.height = c.height;
  blob.header.frame_id = c.frame_id;
  // The driver's layout, as in the recordings: x y z noise float32, intensity uint16, gray uint8.
  const char* names[6] = {"x", "y", "z", "noise", "intensity", "gray"};
  const std::uint32_t offsets[6] = {0, 4, 8, 12, 16, 18};
  const std::uint8_t types[6] = {pcl::PCLPointField::FLOAT32, pcl::PCLPointField::FLOAT32, pcl::PCLPointField::FLOAT32,
                                 pcl::PCLPointField::FLOAT32, pcl::PCLPointField::UINT16, pcl::PCLPointField::UINT8};
  for (int k = 0; k < 6; ++k) {
    pcl::PCLPointField f;
    f.name = names[k];
    f.offset = offsets[k];
    f.datatype = types[k];
    f.count = 1;
    blob.fields.push_back(f);
  }
  blob.point_step = 19;
  blob.row_step = blob.point_step * c.width;
  blob.is_dense = false;
  blob.data.resize(static_cast<std::size_t>(blob.row_step) * c.height);
  auto to_u = [](float v, float hi) { return std::isfinite(v) ? std::clamp(std::round(v), 0.f, hi) : 0.f; };
  for (std::size_t i = 0; i < c.size(); ++i) {
    const float v[4] = {c.points[i].x(), c.points[i].y(), c.points[i].z(), c.noise.empty() ? 0.f : c.noise[i]};
    const std::uint16_t intensity = static_cast<std::uint16_t>(to_u(c.intensity.empty() ? 0.f : c.intensity[i], 65535.f));
    const std::uint8_t gray = static_cast<std::uint8_t>(to_u(c.gray.empty() ? 0.f : c.gray[i], 255.f));
    std::uint8_t* out = blob.data.data() + i * 19;
    std::memcpy(out, v, 16);
    std::memcpy(out + 16, &intensity, 2);
    std::memcpy(out + 18, &gray, 1);
  }
  pcl::PCDWriter w;
  if (w.write(path, blob, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity(), binary) != 0)
    throw Error("cannot write point cloud " + path);
}

}  // namespace crease::io
