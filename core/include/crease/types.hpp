#pragma once
// The data that flows between stages. Plain value types with Eigen members, no PCL or OpenCV,
// so that the public core headers stay light to compile (PCL headers cost tens of seconds per
// translation unit on this class of machine). Frames named by monogram: points in the sensor
// frame `frame_id` unless a type says otherwise; units are metres and radians.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace crease {

/// An organised point cloud (row-major, width x height; NaN marks an invalid pixel) with the
/// PicoFlexx driver's per-point fields. Unorganised clouds have height 1.
struct Cloud {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<Eigen::Vector3f> points;  // m, sensor frame
  std::vector<float> noise;             // m (std dev); empty when the source has none
  std::vector<float> intensity;         // sensor units; empty when absent
  std::vector<float> gray;              // sensor units; empty when absent
  std::string frame_id = "sensor";
  double stamp_s = 0.0;
  std::string origin;  // where it came from (file path, simulator scene), for messages
  /// X_WS: the sensor frame in the robot's world (base) frame, when the robot knows it (forward
  /// kinematics at capture time + the hand-eye calibration; a simulator's camera pose). Empty
  /// for plain recordings. Lets registration start from the known pose instead of searching.
  std::optional<Eigen::Isometry3d> X_WS;

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool organized() const { return height > 1; }
  bool valid(std::size_t i) const { return std::isfinite(points[i].z()); }
  std::size_t count_valid() const;
  /// Throws InputError naming `origin` when sizes disagree or no point is finite.
  void check() const;
};

/// A plane n.x + d = 0 with unit normal n; signed_distance > 0 on the side n points to.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  double signed_distance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
  Eigen::Vector3d project(const Eigen::Vector3d& p) const {
    return p - signed_distance(p) * normal;
  }
  /// Two unit in-plane axes (u, v) with u x v = normal.
  void basis(Eigen::Vector3d& u, Eigen::Vector3d& v) const;
};

/// One value per cloud point (same indexing as the cloud); NaN = not defined there.
struct ScalarField {
  std::vector<float> values;
  std::string unit;
};

/// One flag per cloud point.
struct PointMask {
  std::vector<std::uint8_t> values;
  std::size_t count() const;
};

/// One unit normal per cloud point (NaN where undefined).
struct NormalField {
  std::vector<Eigen::Vector3f> normals;
};

/// Integral images of an organised cloud's point moments, so that the covariance of any image
/// window costs O(1) and cues with different radii (normals, curvature) share one pass over the
/// cloud. Channels per integral cell: n, x, y, z, xx, xy, xz, yy, yz, zz of the points minus
/// `reference` (which keeps the second moments well conditioned). `edge_distance` is each
/// pixel's chamfer distance (px) to the nearest depth change, for `depth_change_factor`; windows
/// shrink to it so they do not straddle depth edges. Both are of the lattice image: cells of
/// `lattice` x `lattice` pixels whose moments are summed (1 = every pixel its own cell), so a
/// window still averages every pixel it covers. Filled by crease::surface::compute_moments.
struct SurfaceMoments {
  std::uint32_t width = 0;   // of the cloud
  std::uint32_t height = 0;
  int lattice = 1;
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();
  float depth_change_factor = 0.02f;
  std::vector<double> integral;      // (lattice rows + 1) x (lattice columns + 1) x 10
  std::vector<float> edge_distance;  // lattice columns x lattice rows
  std::vector<float> cell_depth;     // mean depth of each lattice cell's valid pixels
};

/// A 2D map in a plane: cell (r, c) has centre origin + (c + 0.5) res u + (r + 0.5) res v.
struct Map2D {
  int rows = 0;
  int cols = 0;
  double resolution_m = 0.005;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d u_axis = Eigen::Vector3d::UnitX();
  Eigen::Vector3d v_axis = Eigen::Vector3d::UnitY();
  std::vector<float> data;  // rows * cols, row-major; NaN = no data
  float& at(int r, int c) { return data[static_cast<std::size_t>(r) * cols + c]; }
  float at(int r, int c) const { return data[static_cast<std::size_t>(r) * cols + c]; }
};

/// A closed polygon in 3D (e.g. the bin's top contour), vertices in order.
struct Polygon {
  std::vector<Eigen::Vector3d> vertices;
};

/// The supervoxel graph: nodes with 3D and plane positions, an intensity, adjacency edges.
struct Graph {
  struct Node {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();     // 3D centroid (sensor frame)
    Eigen::Vector3d projected = Eigen::Vector3d::Zero();    // centroid on the reference plane
    double intensity = 0.0;                                 // mean wrinkledness
    int component = -1;
    int point_count = 0;
  };
  std::vector<Node> nodes;
  std::vector<std::pair<int, int>> edges;  // undirected, i < j
  int component_count = 0;
  std::vector<std::vector<int>> adjacency() const;
};

/// A degree-d B-spline through the nodes of one wrinkle path (sensor frame).
struct Spline {
  int id = 0;
  int degree = 2;
  std::vector<Eigen::Vector3d> nodes;         // the path nodes, in path order
  std::vector<double> node_parameters;        // u in [0, 1] of each node
  std::vector<double> knots;
  std::vector<Eigen::Vector3d> control_points;
  Eigen::Vector3d evaluate(double u) const;
  Eigen::Vector3d derivative(double u) const;  // d/du
};

struct SplineSet {
  std::vector<Spline> splines;
};

/// A grasp frame. rotation's columns are (closing, sliding, approach): the fingers close along
/// closing_axis, slide along the wrinkle (sliding_axis) and move in along approach_axis;
/// closing = sliding x approach, so the frame is right-handed.
struct GraspPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double score = 0.0;
  int spline_id = -1;
  double height_above_floor_m = 0.0;
  double depth_below_top_m = 0.0;  // how far the target lies below the local cloth top
  /// How sharply the cloth's top curves down on both sides of the target along the closing
  /// axis (1/m, minus the height field's second derivative there; NaN when not measured). Pads
  /// closing across a crest pinch its flanks face-on; on a flat or sloping patch they pinch the
  /// sheet edge-on, and it slips.
  double crest_curvature_per_m = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3d closing_axis() const { return rotation.col(0); }
  Eigen::Vector3d sliding_axis() const { return rotation.col(1); }
  Eigen::Vector3d approach_axis() const { return rotation.col(2); }
  /// Builds the frame from an approach axis and a sliding axis (made orthogonal to it).
  static GraspPose from_axes(const Eigen::Vector3d& position, const Eigen::Vector3d& approach,
                             const Eigen::Vector3d& sliding);
};

struct PoseList {
  std::vector<GraspPose> poses;
};

/// A rigid transform X_PC: the pose of frame `child` in frame `parent` (Drake monogram style),
/// e.g. X_CM, the machine model M in the camera frame C, or X_CD, the drum frame D (origin at
/// the drum centre, z along the drum axis pointing into the drum) in the camera frame.
struct Transform {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  std::string parent = "sensor";
  std::string child;
  Eigen::Vector3d origin() const { return X.translation(); }
  Eigen::Vector3d z_axis() const { return X.linear().col(2); }
};

/// A single number with a unit.
struct Scalar {
  double value = 0.0;
  std::string unit;
};

/// Joint-space trajectory of a robot (used by planners).
struct JointTrajectory {
  std::vector<std::string> joint_names;
  std::vector<double> times_s;
  std::vector<std::vector<double>> positions;  // per time step, per joint (rad)
  bool reachable = false;
  std::string reason;
};

/// Which simulated scene a frame was rendered from, for a judge that grasps in it: the scene id
/// (`sim:bin:towel:default:7`) and, when it was read from a saved scene, the folder holding its
/// truth.json. A source that renders or replays simulated scenes outputs it as `scene`.
struct SceneRef {
  std::string id;
  std::string directory;
};

/// A stage's account of what it did, for result.json and benchmarks: named numbers (rates,
/// distances, flags as 0/1) and texts. Benchmarks average each number over frames.
struct Report {
  std::vector<std::pair<std::string, double>> numbers;
  std::vector<std::pair<std::string, std::string>> texts;
  void set(const std::string& key, double value);
  void set_text(const std::string& key, const std::string& value);
  const double* number(const std::string& key) const;  // nullptr when absent
};

}  // namespace crease
