#pragma once
// Registering the machine model in a scene (the paper, section IV), and the difference map.
//
// Global step (cold): FPFH features (Rusu et al. 2009) + SampleConsensusPrerejective (Buch et
// al. 2013), both from PCL. The model is static, so its downsampled points, normals, features
// and search trees are built once; per frame only the scene side is computed. The scene is the
// SCP source and the model its target (X_MC), so SCP's target-feature tree is built once too.
// Refinement: point-to-plane ICP against the model's normals, coarse to fine.
// Known pose / warm start: ICP only, from X_CM = X_WC^-1 X_WM or the previous frame's result,
// falling back to the global step when the fitness drops.
#include <crease/machine/model.hpp>

#include <memory>
#include <optional>
#include <string>

namespace crease::machine {

struct RegistrationParams {
  /// The global step: "plane_opening" (default) finds the front plane (RANSAC) and the door
  /// opening on it (a circle of the model's radius through the rim's depth edges), which fixes 5
  /// of the 6 degrees of freedom, then searches the roll about the opening axis by coarse ICP;
  /// "fpfh_scp" is the paper's FPFH + SampleConsensusPrerejective; "plane_template" skips the
  /// opening and matches the front's height classes (below).
  std::string global_method = "plane_opening";
  int roll_steps = 36;              // plane_opening / plane_template: roll hypotheses (every 10 deg)
  /// plane_opening: when no opening hypothesis is accepted (a drum full of cloth leaves no depth
  /// edge at the rim; a view pitched down shows only the lower lip), match the scene's height
  /// classes on its front plane (drum, panel, proud: the ring, the door) against the model's, over
  /// every roll and 2-D translation (cross-correlation), and refine the best matches.
  bool template_fallback = true;
  double template_cell_m = 0.02;    // cell of the class maps (the coarse ICP after the match takes up the rest)
  double ambiguity_angle_rad = 0.087;  // two accepted cold solutions this far apart (5 deg) ...
  double ambiguity_distance_m = 0.03;  // ... or their opening centres this far apart (a slide along an edge) ...
  double ambiguity_fitness = 0.01;     // ... and this close in fitness: refused as ambiguous
  /// A view of flat panel and floor does not fix the slide along them: the smallest eigenvalue of
  /// the inliers' mean n n^T (0: a direction no surface faces; 1/3: all directions alike) under
  /// this is refused, whatever the fitness. On 130 simulated scenes x 3 starts the 7 accepted fits
  /// more than 5 mm off all had <= 0.0058, the two worst (16 and 19 mm) 0.0041 and 0.0047; 7 of
  /// ~380 right ones lie under 0.005.
  double min_slide_constraint = 0.005;
  /// Cold start, when the cloud carries the camera pose and the model its pose in the world (so
  /// which way is up is known even if the start is not trusted): a fit whose machine up is this
  /// far off the world's up is refused (a view of floor, panel and the ring's lower lip also fits
  /// the model upside down). 0 = no check.
  double max_up_error_rad = 20.0 * 3.14159265358979323846 / 180.0;  // 20 deg
  // Global step (fpfh_scp).
  double feature_voxel_m = 0.015;   // scene and model downsampled to this for features
  double normal_radius_m = 0.035;   // normals for the features (model side; the scene uses its own)
  double feature_radius_m = 0.08;   // FPFH support (method.md: 7.5 cm works, 2.5 cm fails on a planar front)
  int global_iterations = 4000;     // SCP RANSAC iterations
  int correspondence_randomness = 3;  // SCP: pick among this many most similar features
  double similarity_threshold = 0.85; // SCP prerejection: edge-length ratio
  double global_inlier_distance_m = 0.02;
  double global_inlier_fraction = 0.25;
  // Refinement.
  double icp_voxel_m = 0.008;       // scene downsampled to this for ICP
  int icp_max_points = 2000;        // then at most this many (evenly strided) take part
  int icp_iterations = 20;
  double icp_start_distance_m = 0.05;  // correspondence gate, shrinking to icp_end_distance_m
  double icp_end_distance_m = 0.008;
  double robust_scale_m = 0.003;    // Cauchy weight scale of the point-to-plane residuals
  // Acceptance.
  double inlier_distance_m = 0.01;  // fitness = fraction of scene points this close to the model
  // Fitness is tested over the scene points that are not in front of the aligned model's front
  // plane: cloth hanging out of the door is what the task looks for, not a sign of a bad fit.
  // A model slid or turned within its own front plane gains nothing from it (the see-through
  // test catches those); `in_front_distance_m` is how far in front a point counts.
  double min_fitness = 0.8;         // right registrations score 0.85-0.97 here, the cloth and unmodelled floor being the rest
  double in_front_distance_m = 0.02;
  double max_in_front = 0.6;        // more of the scene than this in front: refused (the view shows too little machine)
  double max_rmse_m = 0.006;
  double max_see_through = 0.13;    // free-space check: fraction of visible model points the camera sees through
  double min_fitness_minus_see_through = 0.75;  // right registrations: 0.82-0.96 here; slid ones 0.61-0.69
};

struct RegistrationResult {
  bool ok = false;
  std::string mode;                 // cold, warm, known_pose
  std::string reason;               // why it failed, or which fallback happened
  Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();
  double fitness = 0;               // fraction of the scene's ICP points within inlier_distance of the model
  double rmse_m = 0;                // point-to-plane RMS over those inliers
  double closeness = 0;             // mean exp(-r^2 / 2 robust_scale^2) over the scene's ICP points: ranks cold candidates
  double slide_constraint = 0;      // smallest eigenvalue of the inliers' sum n n^T over their count: how well the view fixes the weakest translation
  int scene_points = 0;
  double see_through = 0;           // fraction of the visible model the camera sees through (free-space check)
  double in_front = 0;              // fraction of the scene's ICP points in front of the aligned front plane and off the model (cloth out of place)
  double front_fitness = 0;         // fitness over the points not in front: what acceptance tests
  double features_ms = 0, global_ms = 0, icp_ms = 0;
  bool fell_back = false;           // a warm / known-pose start failed and the global step ran
  bool refined = false;             // X_CM is a refined fit (refused or not); false: no hypothesis was found at all
  bool upright = true;              // false: refused as standing off upright (max_up_error_rad)
};

/// The scene as the registration sees it: valid points with normals (camera frame).
struct ScenePoints {
  std::vector<Eigen::Vector3f> points, normals;
};
/// Valid points of an organised cloud with integral-image normals (NaN-normal points dropped).
ScenePoints scene_points(const Cloud& cloud);

struct Difference;
struct DifferenceParams;

class Registrar {
 public:
  Registrar(const MachineModel& model, const RegistrationParams& params);
  ~Registrar();
  Registrar(const Registrar&) = delete;
  Registrar& operator=(const Registrar&) = delete;

  /// Global step then ICP.
  RegistrationResult cold(const Cloud& cloud);
  /// ICP from an initial X_CM; `mode` names the start (warm, known_pose).
  RegistrationResult refine(const Cloud& cloud, const Eigen::Isometry3d& X_CM_initial, const std::string& mode);
  /// refine(), then cold() when it is not accepted.
  RegistrationResult refine_or_cold(const Cloud& cloud, const Eigen::Isometry3d& X_CM_initial, const std::string& mode);
  const MachineModel& model() const;
  const RegistrationParams& params() const;
  /// The difference map of `cloud` against the model aligned at X_CM (see difference_map).
  Difference difference(const Cloud& cloud, const Eigen::Isometry3d& X_CM, const DifferenceParams& params) const;
  /// Whether the model carries a reflectance (for the difference map's reflectance check).
  bool has_reflectance() const;
  /// How far the door ring's face stands out of the front plane (m): the 90th percentile of the
  /// heights of the model's points on the ring (radially within 3 cm outside the opening); 0
  /// for a flush opening or a model with fewer than 50 points there.
  double ring_face_height() const;

 private:
  void view_check(const Cloud& cloud, const Eigen::Isometry3d& X_CM, const DifferenceParams& params, Difference& d) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct DifferenceParams {
  double resolution_m = 0.005;   // cell of the model's height map on the front plane
  int tolerance_cells = 1;       // the model's height is the max over this many cells around (registration slack)
  double threshold_m = 0.015;    // a scene point this far in front of the model differs
  double inside_margin_m = 0.01; // points deeper than this behind the front plane are inside the drum: not misplaced
  /// Beyond the paper: cloth lying in the door ring's bore (within the opening's radius, lower
  /// above the front than the ring's face, Registrar::ring_face_height) is in the machine, not
  /// misplaced: the door's glass bowl pushes it into the drum as the door closes. false = the
  /// paper: whatever lies in front of the front plane by `threshold` differs.
  bool bore_inside = false;
  int min_component_points = 30; // smaller image blobs of differing points are noise
  double max_distance_m = 0.3;   // a point farther than this from every model point is not compared (unmodelled)
  /// The view check (Registrar::difference, beyond the paper): the aligned model as the camera
  /// sees it, pixel by pixel. On the front outside the door opening, a point this much nearer the
  /// camera than the model's surface along its ray is misplaced (0 = off) ...
  double view_threshold_m = 0.0;
  /// ... and one on that surface whose intensity is off the model's reflectance by more than this
  /// fraction (darker: under 1 - c times; brighter: over 1 / (1 - c)); needs a model with
  /// reflectance and a cloud with intensity. 0 = off.
  double reflectance_contrast = 0.0;
  int view_min_points = 80;  // smaller blobs of such points are not cloth
};

/// The view check's verdict on a pixel (Difference::view_class), for its debug image.
enum class ViewClass : std::uint8_t {
  not_compared = 0,  // invalid, no model along the ray, inside the drum or the opening, grazing
  silhouette,        // on a range step of the model's view: left out
  agrees,            // compared, on the model's surface (or behind it)
  nearer,            // nearer than the model's surface by view_threshold
  reflectance,       // on the surface, its intensity off the model's reflectance
  flagged_height,    // the height test flagged it already
  misplaced_view,    // nearer or reflectance, in a blob big enough: misplaced
};

struct Difference {
  std::vector<float> difference;        // per cloud point: scene height - model height on the front plane (m); NaN = not compared
  std::vector<std::uint8_t> misplaced;  // per cloud point
  std::size_t misplaced_count = 0;
  std::size_t view_compared = 0;   // points the view check compared (0: it did not run)
  std::size_t view_misplaced = 0;  // of the misplaced, those only the view check found
  std::size_t in_bore = 0;         // points that would differ but lie in the door ring's bore (bore_inside)
  /// Per cloud point, what the view check made of it (empty when it did not run): a ViewClass.
  std::vector<std::uint8_t> view_class;
  Plane front_C;                        // the aligned model's front plane, camera frame, normal toward the camera
};

/// The paper's difference map, in two steps:
/// 1. scene and aligned model projected on the model's front plane; a scene point whose height
///    above the plane exceeds the frontmost model point of its cell by `threshold` is a candidate
///    (the paper's difference of point-to-plane distances);
/// 2. a candidate differs when it also lies `threshold` in front of the model surface nearest to
///    it (signed distance along that model point's normal). Step 2 is needed because surfaces
///    that are not parallel to the front (the floor in front of the machine, the drum wall)
///    collapse onto a line in the projection, and a floor seen farther out than the model's
///    captures would otherwise count as cloth.
/// Candidates deeper than inside_margin behind the front are inside the drum, where cloth belongs.
/// Where to look when a registration is refused. A view pitched down onto the panel and the
/// floor, the door ring at its edge, does not fix the machine's position (two flat surfaces
/// leave a slide along them), but the best refused fit is rarely more than a few centimetres
/// off: its door opening tells where to look. The camera turns about its optical centre to put
/// that opening on its optical axis, by at most `max_turn_rad`; the opening's circle and the ring
/// around it then fix what the flat view did not. None when the fit explains too little of the
/// view (front fitness under 0.6) or stands off upright, when the opening lies behind the camera or already within
/// 5 deg of the optical axis, or when the registration was accepted.
struct OpeningLook {
  Eigen::Isometry3d X_SN = Eigen::Isometry3d::Identity();  // the turned camera in the current one
  double turn_rad = 0;
};
std::optional<OpeningLook> look_toward_opening(const MachineModel& model, const RegistrationResult& r, double max_turn_rad);

/// Pose error between two X_CM estimates: translation of the model's opening centre (m) and
/// rotation angle (rad).
std::pair<double, double> pose_error(const MachineModel& model, const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

}  // namespace crease::machine
