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
//
// The model's `intensity` field, when not all zero, is each point's reflectance as the
// captures saw it (intensity x range^2 / |cos| of the incidence angle, the amplitude's falloff
// undone; `crease model` fuses it from captures that carry intensity): what the machine's own
// surface returns, so a cloth lying flat on it, within the depth threshold, still shows by its
// albedo (drum_registration's `reflectance_contrast`).
#include <crease/types.hpp>
#include <optional>
#include <string>
#include <vector>

namespace crease::machine {

struct MachineModel {
  std::vector<Eigen::Vector3f> points;   // M frame, m
  std::vector<Eigen::Vector3f> normals;  // unit, facing out of the machine (toward the viewer)
  std::vector<float> reflectance;        // per point (see above); empty when the captures carried no intensity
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

/// Writes the points (the reflectance, when there is one, as the intensity field) as binary PCD,
/// and the sidecar.
void save_model(const std::string& path, const MachineModel& model);

/// Normals for `points` by PCA over a radius neighbourhood, oriented toward `viewpoint`.
std::vector<Eigen::Vector3f> estimate_normals(const std::vector<Eigen::Vector3f>& points, double radius_m,
                                              const Eigen::Vector3f& viewpoint);

/// One captured point for the model's reflectance: where it lies (M), the unit ray from the
/// capture's camera to it (M), and its intensity times its squared range.
struct ReflectanceSample {
  Eigen::Vector3f point_M = Eigen::Vector3f::Zero(), ray_M = Eigen::Vector3f::UnitZ();
  float intensity_r2 = 0;
};
/// Per model point, the median over the samples nearest to it (within `max_distance_m`) of
/// intensity x range^2 / |cos| of the angle between the ray and the model's normal there (normals
/// over `normal_radius_m`); samples seen at more than 70 deg from the normal are left out (their
/// amplitude is mostly the edge's). 0 where no sample is left.
std::vector<float> fuse_reflectance(const std::vector<Eigen::Vector3f>& model_points, const std::vector<ReflectanceSample>& samples,
                                    double normal_radius_m, double max_distance_m);

/// A cloud's rays as points (x/z, y/z, 0), the pixel each came from, and a pixel's angular size
/// (the median gap between neighbouring rays along a row): the view check and the carving look
/// points up by ray, so the lens's distortion is in them. Empty (gap 0) when fewer than 100
/// valid pixels lie 5 cm or more ahead of the camera.
struct CloudRays {
  std::vector<Eigen::Vector3f> rays;
  std::vector<std::size_t> pixel;
  float gap = 0;
};
CloudRays cloud_rays(const Cloud& cloud);

/// One capture of the empty machine, for free-space carving: its organised cloud (camera frame)
/// and where its camera was in M.
struct Capture {
  Cloud cloud;
  Eigen::Isometry3d X_MC = Eigen::Isometry3d::Identity();
};
/// Free-space carving of fused model points: per point, the number of captures that saw past it,
/// i.e. where the point falls in a capture's view (the capture's own rays, so its lens distortion
/// is in them) and that pixel and its 8 neighbours all hold a point more than `margin_m` farther
/// along their rays. A surface cannot be seen through: such a point is a time-of-flight mixed
/// pixel (the sensor averages two depths at an edge, a point in the air between them) or noise,
/// not the machine. Points a capture does not see, or sees near an invalid pixel, get no vote.
std::vector<int> seen_through(const std::vector<Eigen::Vector3f>& points_M, const std::vector<Capture>& captures, double margin_m);

/// Captures fused into model points (`crease model`): every valid point of every capture in M,
/// voxel-downsampled, carved (seen_through, when carve_m > 0 and there are two captures or more),
/// and the reflectance fused from the captures that carry intensity (empty when none does).
struct FusedCaptures {
  std::vector<Eigen::Vector3f> points;
  std::vector<float> reflectance;
  std::size_t carved = 0;  // points dropped by the carving
};
FusedCaptures fuse_captures(const std::vector<Capture>& captures, double voxel_m, double carve_m);

/// Voxel-grid downsampling (PCL VoxelGrid): one centroid per occupied cell.
std::vector<Eigen::Vector3f> voxel_downsample(const std::vector<Eigen::Vector3f>& points, double voxel_m);

}  // namespace crease::machine
