#pragma once
#include <crease/types.hpp>
#include <string>

namespace crease::ply {
/// Writes an ASCII PLY of the masked points (grey) plus every grasp frame as coloured axis
/// glyphs (points along closing = red, sliding = green, approach = blue, `len` m long).
void write_cloud_with_frames(const std::string& path, const Cloud& cloud,
                             const std::vector<std::uint8_t>& mask,
                             const std::vector<GraspPose>& frames, double len = 0.05);
}  // namespace crease::ply
