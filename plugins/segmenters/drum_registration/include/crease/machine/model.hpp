#pragma once
// The washing-machine model P_O (the paper, section IV): a point cloud of the machine front with
// the door open and no cloth, in its own frame M, with the geometry the recovery task needs
// stored beside it in `<model>.yaml`:
//
//   crease_machine_model: 1
//   front_plane: [nx, ny, nz, d]     # the front face in M, normal out of the machine
//   opening_centre: [x, y, z]        # centre of the door opening on the front face (m, M)
//   opening_radius: 0.15             # m
//   drum_centre: [x, y, z]           # m, M
//   drum_axis: [x, y, z]             # unit, pointing into the drum
//   X_WM: {position: [x, y, z], orientation_xyzw: [x, y, z, w]}   # optional: M in the robot's world
//
// A user-supplied PCD/PLY without a sidecar is accepted when the geometry is given otherwise
// (the drum_registration parameters); `crease model` writes both files.
#include <crease/types.hpp>
#include <optional>
#include <string>
#include <vector>

namespace crease::machine {

struct MachineModel {
  std::vector<Eigen::Vector3f> points;   // M frame, m
  std::vector<Eigen::Vector3f> normals;  // unit, facing out of the machine (toward the viewer)
  Plane front;                           // in M, normal out of the machine
  Eigen::Vector3d opening_centre = Eigen::Vector3d::Zero();
  double opening_radius_m = 0.15;
  Eigen::Vector3d drum_centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d drum_axis = -Eigen::Vector3d::UnitY();  // into the drum
  std::optional<Eigen::Isometry3d> X_WM;                   // machine in the robot world, if calibrated
  std::string path;                                        // where it was read from (messages)
};

/// A model file from a path (absolute, or relative to the working directory) or a name looked up
/// as NAME/NAME.pcd in $CREASE_MODEL_PATH, then <exe>/../share/crease/models. Throws InputError
/// listing where it looked.
std::string find_model(const std::string& name_or_path);

/// Sidecar path of a model file: "front.pcd" -> "front.yaml".
std::string sidecar_path(const std::string& model_path);

/// Reads the points (PCD or PLY through the project's reader) and, when present, the sidecar.
/// Throws InputError naming the path for a missing, empty or unreadable model and ConfigError
/// (file:line:col, key) for a bad sidecar. `geometry_required`: without a sidecar, throw.
MachineModel load_model(const std::string& path, bool geometry_required = true);
bool has_sidecar(const std::string& model_path);

/// Writes the points as binary PCD (x y z normal_x normal_y normal_z) and the sidecar.
void save_model(const std::string& path, const MachineModel& model);

/// Normals for `points` by PCA over a radius neighbourhood, oriented toward `viewpoint`.
std::vector<Eigen::Vector3f> estimate_normals(const std::vector<Eigen::Vector3f>& points, double radius_m,
                                              const Eigen::Vector3f& viewpoint);

/// Voxel-grid downsampling (PCL VoxelGrid): one centroid per occupied cell.
std::vector<Eigen::Vector3f> voxel_downsample(const std::vector<Eigen::Vector3f>& points, double voxel_m);

}  // namespace crease::machine
