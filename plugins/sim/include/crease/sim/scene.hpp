#pragma once
// The simulated world: Bullet soft-body cloth in a bin or at a washing-machine door, generated
// reproducibly from (scene kind, cloths, stiffness, seed), with its ground truth.
// World frame: z up, ground at z = 0, metres. Settings follow ../shared/docs/simulation.md.
#include <crease/types.hpp>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace crease::sim {

struct Mesh {
  std::string name;
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
  double albedo = 0.5;
};

/// A cloth type: patch size, mass and bending stiffness (simulation.md: 0.1 soft, 0.5 stiff).
struct ClothKind {
  std::string name;
  double length_m = 0.5, width_m = 0.3;
  double mass_kg = 0.05;
  double bending_stiffness = 0.1;
  double albedo = 0.5;
};
std::vector<std::string> cloth_kind_names();
/// `stiffness`: "default" (the kind's own: jeans stiff, others soft), "soft" or "stiff".
/// Throws Error listing the known kinds.
ClothKind cloth_kind(const std::string& name, const std::string& stiffness = "default");

/// A cloth is a patch of nodes this far apart (simulation.md: 10 mm), node index i + j * nx with
/// i along its length and j along its width.
constexpr double kClothNodeSpacing = 0.01;
/// Where node `node` lies on the flat sheet of `kind`: (u, v) from the sheet's centre along its
/// length and width (m), how far in from the nearest edge, and how far the farthest corner is
/// (the longest the cloth can hang below a hold there). Throws Error for a node it does not have.
struct SheetPoint {
  double u_m = 0, v_m = 0, from_edge_m = 0, farthest_corner_m = 0;
};
SheetPoint sheet_point(const ClothKind& kind, int node);

/// bin: clothes dropped crumpled into a bin. bin_over_rim: the same, and the last cloth laid
/// across a wall so that part of it hangs over the rim (the rim hidden there). bin_flat: one
/// cloth spread flat over most of the bin floor, with low waves (the last, thin cloth of a bin).
/// drum: one cloth left hanging out of a washing machine's door; drum_empty: the machine alone.
enum class SceneKind { bin, drum, drum_empty, bin_over_rim, bin_flat };
const char* scene_kind_name(SceneKind k);
/// True for the kinds with a bin (bin, bin_over_rim, bin_flat).
bool is_bin_scene(SceneKind k);
SceneKind scene_kind_from_name(const std::string& name);  // throws Error listing the kinds

struct SceneSpec {
  SceneKind kind = SceneKind::bin;
  std::vector<std::string> cloths = {"towel"};  // ignored for drum_empty
  std::string stiffness = "default";
  std::uint64_t seed = 7;
  /// Set on a scene that an episode changed (grasps, loads): "pick3", "load2". The static
  /// geometry and camera come from (kind, seed); the cloths from the episode.
  std::string state;
  /// "sim:bin:towel+small_towel:default:7" (":<state>" when set): carried in Cloud::origin so
  /// a judge downstream can find the scene a cloud was rendered from.
  std::string id() const;
  /// Throws Error when `id` is not a scene id.
  static SceneSpec parse(const std::string& id);
  static bool is_id(const std::string& text);
};

struct BinGeometry {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  // bin centre on the ground, x along length
  double inner_length_m = 0.50, inner_width_m = 0.38, height_m = 0.12, wall_m = 0.02;
  double floor_top_z = 0.02;  // world z of the floor's top face
  double rim_z = 0.12;        // world z of the rim
};

struct MachineGeometry {
  Eigen::Isometry3d X_WM = Eigen::Isometry3d::Identity();  // opening centre on the front face; y = outward normal
  Eigen::Vector3d opening_centre_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d drum_centre_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d front_normal_W = Eigen::Vector3d::UnitY();
  double opening_radius_m = 0.15, drum_radius_m = 0.24, drum_depth_m = 0.40, panel_thickness_m = 0.02;
  /// The door ring (gasket and hinge ring) stands this far out of the front around the opening:
  /// a cloth left over its lower lip hangs free in front of the panel, as in the real recording.
  double lip_depth_m = 0.07;
  double door_ring_wall_m = 0.015, drum_wall_m = 0.02;
  /// The cabinet the drum sits in, from the front face back to the drum's back plate: its half
  /// width and its bottom and top relative to the opening centre (the ground is at -0.45).
  double cabinet_half_width_m = 0.30, cabinet_bottom_m = -0.449, cabinet_top_m = 0.40;
};

/// Where `p` (world) lies inside the machine's solid parts: the front panel around the opening,
/// the cabinet around the drum (as a real machine's, closed), the door ring. Cloth is never
/// there; the world keeps it out (World's step) and the loop's figures check it.
bool inside_machine_solid(const MachineGeometry& m, const Eigen::Vector3d& p);
/// How deep `p` lies in the machine's solid parts: its distance to the nearest face (0 outside).
double machine_solid_depth(const MachineGeometry& m, const Eigen::Vector3d& p);
/// Bullet's contact holds a resting cloth node up to this deep in the machine's surfaces (the
/// cloth's 4 mm margin, the 8 mm SDF over 15-20 mm walls); deeper is a leak. The world corrects
/// only deeper nodes and the loop's figures count only those.
inline constexpr double kMachineContactTolerance_m = 0.005;
/// The fraction of `nodes` deeper than `deeper_than_m` inside the machine's solid parts (0 in a
/// sound scene).
double fraction_in_machine_solid(const MachineGeometry& m, const std::vector<Eigen::Vector3d>& nodes,
                                 double deeper_than_m = kMachineContactTolerance_m);

struct Truth {
  SceneSpec spec;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  // camera optical frame in world
  std::optional<BinGeometry> bin;
  std::optional<MachineGeometry> machine;
  /// The surface the jaw-tip clearance is measured from: bin floor or machine front (world).
  Plane reference_plane;
  std::vector<std::string> cloth_names;
  std::vector<std::vector<Eigen::Vector3d>> cloth_nodes;       // settled, world
  std::vector<std::vector<Eigen::Vector3i>> cloth_triangles;
  /// A generated hanging scene: how its cloth hangs out of the door, "rope" (gathered, as in
  /// drum/hanging_1) or "sheet"; empty otherwise.
  std::string hanging;
  int generation_attempts = 0;
  double generation_wall_s = 0;
};

class World {
 public:
  /// Builds the scene and runs the generation (drop, settle). Throws Error if no valid scene
  /// results after a few re-drops.
  static std::unique_ptr<World> generate(const SceneSpec& spec);
  /// A world whose cloths start at rest at the truth's node positions (no generation).
  static std::unique_ptr<World> restore(const Truth& truth);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const Truth& truth() const;
  /// Static geometry and the cloths as they are now (world frame).
  std::vector<Mesh> meshes() const;
  std::vector<std::vector<Eigen::Vector3d>> cloth_nodes() const;
  void step(int steps);
  static constexpr double kStep = 1.0 / 240.0;

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  explicit World(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Settled scenes by id, shared in the process (the source that renders a scene and the
/// judge that grasps in it both link this library): generated once, then reused.
std::shared_ptr<const Truth> cached_scene(const SceneSpec& spec);
/// Registers a truth read from disk (or a view of a scene from another camera) so that a judge
/// finds the clouds that came from it; returns the shared copy. It takes the truth by value and
/// makes the shared pointer here, in this library: a pointer made in a plugin would leave its
/// deleter in that plugin's code, and the process-wide cache outlives the plugins (a crash at
/// exit once a registry has unloaded them).
std::shared_ptr<const Truth> remember_scene(Truth truth);
std::shared_ptr<const Truth> find_scene(const std::string& id);

/// Dataset IO: truth.json + cloth_<i>.ply (+ static.ply); float-exact node positions.
void save_truth(const std::string& directory, const Truth& truth, const std::vector<Mesh>& static_meshes);
Truth load_truth(const std::string& directory);

/// A machine scene's camera `lower` metres down (world z), turned by the least rotation to look
/// at the point of the machine front its optical axis met, so the door stays in view (`crease
/// sim --lower`: model captures from below the door ring's lower lip). Throws Error for a scene
/// without a machine or a camera that does not face the front.
Eigen::Isometry3d lowered_camera(const Truth& truth, double lower);

/// Fraction of a cloth's nodes with world z above `z`.
double fraction_above(const std::vector<Eigen::Vector3d>& nodes, double z);
/// Recovery-task measures: nodes in the drum behind the panel (inside) / in front of the panel
/// beyond 5 mm (outside).
double fraction_inside_drum(const MachineGeometry& m, const std::vector<Eigen::Vector3d>& nodes);
double fraction_outside_machine(const MachineGeometry& m, const std::vector<Eigen::Vector3d>& nodes);
/// Nodes hanging out of the door: in front of the panel and outside the door ring's tube (over
/// its lip or in front of it), not merely lying in the ring.
double fraction_hanging_out(const MachineGeometry& m, const std::vector<Eigen::Vector3d>& nodes);

}  // namespace crease::sim
