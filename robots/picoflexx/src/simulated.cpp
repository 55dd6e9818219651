#include <crease/picoflexx/simulated.hpp>

namespace crease::picoflexx {

Cloud render_world(const Sensor& sensor, const std::vector<sim::Mesh>& meshes, const Eigen::Isometry3d& X_WC,
                   const std::string& scene_id, std::uint64_t noise_seed) {
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  std::vector<std::vector<Eigen::Vector3d>> camera_vertices(meshes.size());
  std::vector<MeshView> views;
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    for (const auto& v : meshes[i].vertices) camera_vertices[i].push_back(X_CW * v);
    views.push_back({&camera_vertices[i], &meshes[i].triangles, meshes[i].albedo});
  }
  Cloud cloud = sensor.render(views, noise_seed);
  cloud.origin = scene_id;
  return cloud;
}

Cloud render_truth(const Sensor& sensor, const sim::Truth& truth, std::uint64_t noise_seed) {
  const auto world = sim::World::restore(truth);
  return render_world(sensor, world->meshes(), truth.X_WC, truth.spec.id(), noise_seed);
}

}  // namespace crease::picoflexx
