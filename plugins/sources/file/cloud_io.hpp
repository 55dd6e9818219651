#pragma once
// Reading point-cloud files (PCD, PLY; cloud_formats.hpp) and writing PCD through PCL, keeping organisation and the
// PicoFlexx driver's extra fields (noise, intensity, gray).
#include "cloud_formats.hpp"

#include <crease/types.hpp>
#include <string>

namespace crease::io {
/// Throws InputError naming the path and the reason (missing, empty, truncated, not a cloud).
Cloud read_cloud(const std::string& path, const ReadLimits& limits = {});
/// A decoded file as a Cloud (x, y, z required; noise, intensity, gray kept); checks it.
Cloud to_cloud(const RawCloud& raw, const std::string& origin);
/// Binary PCD with fields x y z noise intensity gray (the ROS driver's layout); organised.
void write_pcd(const std::string& path, const Cloud& cloud, bool binary = true);
}  // namespace crease::io
