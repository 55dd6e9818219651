#pragma once
// Bullet internals of crease::sim::World, shared by the scene generator and the judge.
#include <crease/sim/scene.hpp>

#include <BulletSoftBody/btSoftBody.h>
#include <BulletSoftBody/btSoftBodyHelpers.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>

#include <random>

namespace crease::sim {

inline btVector3 bt(const Eigen::Vector3d& v) { return {btScalar(v.x()), btScalar(v.y()), btScalar(v.z())}; }
inline Eigen::Vector3d eig(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
btTransform bt(const Eigen::Isometry3d& X);

struct World::Impl {
  Impl();
  ~Impl();
  btSoftBodyRigidBodyCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  std::unique_ptr<btSoftRigidDynamicsWorld> world;

  struct Body {
    std::string name;
    std::unique_ptr<btCollisionShape> shape;
    std::unique_ptr<btDefaultMotionState> motion;
    std::unique_ptr<btRigidBody> body;
  };
  std::vector<std::unique_ptr<Body>> statics;
  std::vector<std::unique_ptr<Body>> kinematics;  // gripper fingers
  std::vector<Mesh> static_meshes;

  struct ClothBody {
    ClothKind kind;
    btSoftBody* body = nullptr;                 // owned: deleted in ~Impl
    std::vector<Eigen::Vector2d> rest;          // node position in the flat patch (m)
    std::vector<Eigen::Vector3i> triangles;
    std::vector<Eigen::Vector3d> set_shape;     // empty, or the shape its bending links rest in
  };
  std::vector<ClothBody> cloths;
  Truth truth;
  double self_contact_distance_m = 0.008;

  void add_static_convex(const std::string& name, const std::vector<Eigen::Vector3d>& points_W,
                         const std::vector<Eigen::Vector3i>& faces, double albedo);
  void add_static_box(const std::string& name, const Eigen::Isometry3d& X_W, const Eigen::Vector3d& half, double albedo);
  btRigidBody* add_kinematic_box(const std::string& name, const Eigen::Vector3d& half);
  ClothBody& add_cloth(const ClothKind& kind, const Eigen::Isometry3d& X_W_patch);
  /// Gives the cloth a set: its bending links rest at their lengths in `shape` (one point per
  /// node); its stretch links keep the flat patch's lengths.
  void set_cloth(ClothBody& cloth, const std::vector<Eigen::Vector3d>& shape);
  void remove_cloth(std::size_t i);
  void set_damping(double d);
  // Voxel of Bullet's sparse signed-distance cache (cell edge; 4x4x4 samples per cell, so a
  // sample every third of it). Clears the cache.
  void set_sdf_voxel(double voxel_m);
  void step();
  void separate_cloth_nodes();
  /// A node deeper than kMachineContactTolerance_m in the machine's solid parts goes back out by
  /// the face it entered (machine_solid.cpp); its velocity into the solid is removed, with
  /// Coulomb friction on the rest. Counts in `machine_escapes`.
  void keep_cloth_out_of_machine();
  long machine_escapes = 0;
  bool touches_static(btCollisionObject* obj, std::string* name);
};

// ---- generation helpers shared by scene.cpp (generate), motions.cpp and episode.cpp
struct Rng {
  explicit Rng(std::uint64_t seed) : engine(seed) {}
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(engine); }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(engine); }
  std::mt19937_64 engine;
};
std::vector<Eigen::Vector3d> nodes_of(const btSoftBody* b);
/// Friction of the static bodies and the fingers; a cloth's contact with them has kDF times this.
inline constexpr double kRigidFriction = 0.8;
int steps_for(double seconds);
/// Holding a node: zero inverse mass, moved by hand (pin); release gives its mass back.
void hold_node(btSoftBody* b, int node);
void release_node(btSoftBody* b, int node, btScalar mass);
void pin(btSoftBody* b, int node, const Eigen::Vector3d& x);
double lerp(double a, double b, double s);
double fraction_outside_bin(const BinGeometry& b, const std::vector<Eigen::Vector3d>& nodes);
/// Where a node at `p` inside the machine's solid leaves it: `margin` outside the face nearest
/// `from` (where it was a step before; when that was inside too, the face nearest `p`).
Eigen::Vector3d machine_solid_exit(const MachineGeometry& m, const Eigen::Vector3d& p, const Eigen::Vector3d& from, double margin);
/// The generation motions (motions.cpp); each returns whether the cloth settled as intended.
bool drop_into_bin(World::Impl& w, const ClothKind& kind, const BinGeometry& bin, Rng& rng);
bool drape_over_rim(World::Impl& w, const ClothKind& kind, const BinGeometry& bin, Rng& rng);
bool spread_in_bin(World::Impl& w, const ClothKind& kind, const BinGeometry& bin, Rng& rng);
/// `fixed_depth` >= 0: a robot's load to that depth (episodes); else the generator's adaptive one.
/// `held` >= 0: hang it from that node (a robot's grasp) instead of a corner or a short edge.
/// `feed_m` > 0: rise that far inside the drum before letting go (a robot's load; the generator's
/// loads go down toward the drum's floor). `simulated_s`: the carry's and the settle's seconds.
bool load_into_drum(World::Impl& w, const ClothKind& kind, const MachineGeometry& m, Rng& rng, double& depth_bias, std::string* why,
                    double fixed_depth = -1.0, int held = -1, double feed_m = 0.0, double* simulated_s = nullptr);

/// The generator's loading motion, for episodes (episode.cpp): a new cloth of `kind` held by a
/// corner or a short edge is carried through the door ring to `depth_m` past the front and
/// released (after rising `feed_m` inside the drum), then left to settle. Returns the simulated
/// seconds it took.
double carry_cloth_into_drum(World::Impl& w, const ClothKind& kind, double depth_m, std::uint64_t seed, int held_node = -1,
                             double feed_m = 0.0);

/// A robot's load: a new cloth of `kind` hangs from `held_node` (-1: the middle of a short edge)
/// at the path's first point, is carried along `tip_path_W` (the jaw tips, world, one point every
/// `path_dt_s`) and released at its end, then left to settle. Returns the simulated seconds.
double carry_cloth_along(World::Impl& w, const ClothKind& kind, const std::vector<Eigen::Vector3d>& tip_path_W, double path_dt_s,
                         int held_node = -1);

}  // namespace crease::sim
