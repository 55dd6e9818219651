#pragma once
// Rendering a simulated world's meshes through the PicoFlexx model at the scene's camera pose.
#include <crease/picoflexx/sensor.hpp>
#include <crease/sim/scene.hpp>

namespace crease::picoflexx {
/// Renders `meshes` (world frame) seen from X_WC; the cloud's origin is the scene id, so a
/// judge downstream can find the scene.
Cloud render_world(const Sensor& sensor, const std::vector<sim::Mesh>& meshes, const Eigen::Isometry3d& X_WC,
                   const std::string& scene_id, std::uint64_t noise_seed);
/// Renders the settled scene of `truth` (static geometry rebuilt, cloths at the truth's nodes).
Cloud render_truth(const Sensor& sensor, const sim::Truth& truth, std::uint64_t noise_seed);
}  // namespace crease::picoflexx
