#include <crease/error.hpp>
#include <crease/perception/ply.hpp>

#include <fstream>

namespace crease::ply {

void write_cloud_with_frames(const std::string& path, const Cloud& cloud, const std::vector<std::uint8_t>& mask,
                             const std::vector<GraspPose>& frames, double len) {
  struct V {
    Eigen::Vector3f p;
    unsigned char r, g, b;
  };
  std::vector<V> vs;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.valid(i) && (mask.empty() || mask[i])) vs.push_back({cloud.points[i], 170, 170, 170});
  const int steps = 25;
  for (const auto& f : frames)
    for (int a = 0; a < 3; ++a)
      for (int s = 0; s <= steps; ++s) {
        Eigen::Vector3d p = f.position + (len * s / steps) * f.rotation.col(a);
        vs.push_back({p.cast<float>(), static_cast<unsigned char>(a == 0 ? 255 : 0),
                      static_cast<unsigned char>(a == 1 ? 255 : 0), static_cast<unsigned char>(a == 2 ? 255 : 0)});
      }
  std::ofstream f(path);
  if (!f) throw Error("cannot write " + path);
  f << "ply\nformat ascii 1.0\ncomment crease: segmented cloud + grasp frames (x red = closing, y green = "
       "sliding, z blue = approach)\nelement vertex "
    << vs.size() << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar "
                    "green\nproperty uchar blue\nend_header\n";
  for (const auto& v : vs) f << v.p.x() << ' ' << v.p.y() << ' ' << v.p.z() << ' ' << int(v.r) << ' ' << int(v.g) << ' ' << int(v.b) << '\n';
  if (!f) throw Error("failed writing " + path);
}

}  // namespace crease::ply
