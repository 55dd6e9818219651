#pragma once
// Reading and writing point-cloud files (PCD, PLY) through PCL, keeping organisation and the
// PicoFlexx driver's extra fields (noise, intensity, gray).
#include <crease/types.hpp>
#include <string>

namespace crease::io {
/// Throws InputError naming the path and the reason (missing, empty, truncated, not a cloud).
Cloud read_cloud(const std::string& path);
/// Binary PCD with fields x y z noise intensity gray (the ROS driver's layout); organised.
void write_pcd(const std::string& path, const Cloud& cloud, bool binary = true);
}  // namespace crease::io
