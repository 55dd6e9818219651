#include "cloud_io.hpp"

#include <crease/error.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace crease::io {
namespace fs = std::filesystem;

namespace {
// The file mapped read-only: the header is checked before any of the body is touched, and a
// header can make us allocate no more than ReadLimits allows, whatever the file's size.
class MappedFile {
 public:
  explicit MappedFile(const std::string& path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw InputError("cannot read point cloud '" + path + "': " + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd_);
      throw InputError("cannot read point cloud '" + path + "': not a regular file");
    }
    size_ = static_cast<std::size_t>(st.st_size);
    if (size_ == 0) {
      ::close(fd_);
      throw InputError("cannot read point cloud '" + path + "': the file is empty");
    }
    data_ = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd_, 0);
    if (data_ == MAP_FAILED) {
      const int e = errno;
      ::close(fd_);
      throw InputError("cannot read point cloud '" + path + "': " + std::strerror(e));
    }
  }
  ~MappedFile() {
    ::munmap(data_, size_);
    ::close(fd_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  std::string_view bytes() const { return {static_cast<const char*>(data_), size_}; }

 private:
  int fd_ = -1;
  void* data_ = nullptr;
  std::size_t size_ = 0;
};
}  // namespace

Cloud to_cloud(const RawCloud& raw, const std::string& origin) {
  const std::size_t n = static_cast<std::size_t>(raw.width) * raw.height;
  const auto *fx = raw.field("x"), *fy = raw.field("y"), *fz = raw.field("z");
  if (!fx || !fy || !fz) {
    std::string names;
    for (const auto& f : raw.fields) names += " " + f.name;
    throw InputError("point cloud '" + origin + "' has no x, y, z fields (its fields:" + names + ")");
  }
  Cloud c;
  c.width = raw.width;
  c.height = raw.height;
  c.origin = origin;
  c.frame_id = "pico_flexx_optical_frame";
  c.points.resize(n);
  const auto *fn = raw.field("noise"), *fi = raw.field("intensity"), *fg = raw.field("gray");
  if (fn) c.noise.resize(n);
  if (fi) c.intensity.resize(n);
  if (fg) c.gray.resize(n);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t pixel = 0; pixel < n; ++pixel) {
    if (!raw.index.empty() && raw.index[pixel] < 0) {  // a pixel the file did not store
      c.points[pixel].setConstant(nan);
      if (fn) c.noise[pixel] = nan;
      if (fi) c.intensity[pixel] = nan;
      if (fg) c.gray[pixel] = nan;
      continue;
    }
    const std::size_t i = raw.index.empty() ? pixel : static_cast<std::size_t>(raw.index[pixel]);
    auto& point = c.points[pixel];
    point = {raw.value(i, *fx), raw.value(i, *fy), raw.value(i, *fz)};
    // A point with any non-finite coordinate is invalid: normalise to all-NaN.
    if (!std::isfinite(point.x()) || !std::isfinite(point.y()) || !std::isfinite(point.z())) point.setConstant(nan);
    if (fn) c.noise[pixel] = raw.value(i, *fn);
    if (fi) c.intensity[pixel] = raw.value(i, *fi);
    if (fg) c.gray[pixel] = raw.value(i, *fg);
  }
  c.check();
  return c;
}

Cloud read_cloud(const std::string& path, const ReadLimits& limits) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError("cannot read point cloud '" + path + "': no such file");
  if (fs::is_directory(path, ec)) throw InputError("cannot read point cloud '" + path + "': it is a directory");
  auto ext = fs::path(path).extension().string();
  for (auto& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (ext != ".pcd" && ext != ".ply")
    throw InputError("cannot read point cloud '" + path + "': unknown extension '" + ext + "' (expected .pcd or .ply)");
  MappedFile file(path);
  RawCloud raw;
  try {
    raw = ext == ".pcd" ? decode_pcd(file.bytes(), limits) : decode_ply(file.bytes(), limits);
  } catch (const FormatError& e) {
    throw InputError("cannot read point cloud '" + path + "': not a valid " + ext.substr(1) + " file: " + e.what());
  } catch (const std::bad_alloc&) {
    throw InputError("cannot read point cloud '" + path + "': out of memory decoding it");
  }
  return to_cloud(raw, path);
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
