// Segmenter `drum_registration` (the paper, section IV): registers the stored machine model P_O
// in the scene and keeps the points that differ from it, the misplaced cloth.
//
// 1. Start: `known_pose` when the cloud carries the camera pose (robot FK + hand-eye) and the
//    model its pose in the world; `warm` from the previous frame's result (a static machine);
//    else `cold`: FPFH + SampleConsensusPrerejective. Warm and known-pose starts run ICP only and
//    fall back to the global step when the fitness drops.
// 2. Point-to-plane ICP, coarse to fine. Not accepted (fitness, inlier RMSE) = the frame ends
//    `registration_failed` with the reason, and never yields a grasp. When the source can move
//    its camera, a refused view is taken again, turned toward the door opening of the best
//    refused fit (a view pitched onto panel and floor does not fix the machine's position; one
//    centred on the opening does).
// 3. Difference map on the aligned model's front plane; no differing points = the frame ends
//    `nothing_to_recover`, if the view shows the front below the door opening, where a cloth
//    left over the lip hangs. If it does not (the camera looks too high), the frame ends
//    `look_again`, asking the camera to pitch down until it does: "nothing differs" is only
//    true of what was seen.
#include <crease/machine/registration.hpp>
#include <crease/perception/debug_image.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>

#include <opencv2/imgproc.hpp>

using namespace crease;

namespace {
Transform make_transform(const Eigen::Isometry3d& X, const std::string& child) {
  Transform t;
  t.X = X;
  t.child = child;
  return t;
}

// Drum frame in the camera: origin at the drum centre, z along the axis into the drum.
Transform drum_frame(const machine::MachineModel& m, const Eigen::Isometry3d& X_CM) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d z = (X_CM.linear() * m.drum_axis).normalized();
  Eigen::Vector3d x = z.unitOrthogonal();
  X.linear().col(0) = x;
  X.linear().col(1) = z.cross(x);
  X.linear().col(2) = z;
  X.translation() = X_CM * m.drum_centre;
  return make_transform(X, "drum");
}

// The door opening's edge on the front face (the model's opening centre and radius), camera frame.
Polygon opening_edge(const machine::MachineModel& m, const Eigen::Isometry3d& X_CM) {
  const Eigen::Vector3d n = (X_CM.linear() * m.front.normal).normalized();
  const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u), o = X_CM * m.opening_centre;
  Polygon edge;
  constexpr int kVertices = 48;
  for (int k = 0; k < kVertices; ++k) {
    const double t = 2 * M_PI * k / kVertices;
    edge.vertices.push_back(o + m.opening_radius_m * (std::cos(t) * u + std::sin(t) * v));
  }
  return edge;
}

// Model points projected into the image (pinhole fitted to the cloud) over the depth image.
void draw_model(cv::Mat& img, const Pinhole& K, const machine::MachineModel& m, const Eigen::Isometry3d& X_CM, const cv::Scalar& colour) {
  for (std::size_t i = 0; i < m.points.size(); i += 3) {
    const Eigen::Vector3d q = X_CM * m.points[i].cast<double>();
    if (q.z() <= 0.05) continue;
    const cv::Point px = vis::to_pixel(K, q);
    if (px.x >= 0 && px.y >= 0 && px.x < img.cols && px.y < img.rows) img.at<cv::Vec3b>(px) = cv::Vec3b(colour[0], colour[1], colour[2]);
  }
}
}  // namespace

namespace {
// The plugin's parameters, declared once (crease/param_struct.hpp).
struct Params {
  std::string model;
  std::string start = "auto";
  std::string global_method = machine::RegistrationParams().global_method;
  long long roll_steps = machine::RegistrationParams().roll_steps;
  bool template_fallback = machine::RegistrationParams().template_fallback;
  double feature_voxel = machine::RegistrationParams().feature_voxel_m;
  double normal_radius = machine::RegistrationParams().normal_radius_m;
  double feature_radius = machine::RegistrationParams().feature_radius_m;
  long long global_iterations = machine::RegistrationParams().global_iterations;
  long long correspondence_randomness = machine::RegistrationParams().correspondence_randomness;
  double similarity_threshold = machine::RegistrationParams().similarity_threshold;
  double global_inlier_distance = machine::RegistrationParams().global_inlier_distance_m;
  double global_inlier_fraction = machine::RegistrationParams().global_inlier_fraction;
  double icp_voxel = machine::RegistrationParams().icp_voxel_m;
  long long icp_iterations = machine::RegistrationParams().icp_iterations;
  double icp_start_distance = machine::RegistrationParams().icp_start_distance_m;
  double icp_end_distance = machine::RegistrationParams().icp_end_distance_m;
  double robust_scale = machine::RegistrationParams().robust_scale_m;
  double inlier_distance = machine::RegistrationParams().inlier_distance_m;
  double min_fitness = machine::RegistrationParams().min_fitness;
  double max_rmse = machine::RegistrationParams().max_rmse_m;
  double resolution = machine::DifferenceParams().resolution_m;
  long long tolerance_cells = machine::DifferenceParams().tolerance_cells;
  double threshold = machine::DifferenceParams().threshold_m;
  double inside_margin = machine::DifferenceParams().inside_margin_m;
  bool bore_inside = machine::DifferenceParams().bore_inside;
  long long min_component_points = machine::DifferenceParams().min_component_points;
  double max_distance = machine::DifferenceParams().max_distance_m;
  double view_threshold = machine::DifferenceParams().view_threshold_m;
  double reflectance_contrast = machine::DifferenceParams().reflectance_contrast;
  long long view_min_points = machine::DifferenceParams().view_min_points;
  long long icp_max_points = machine::RegistrationParams().icp_max_points;
  long long min_points = 80;
  double watch_below = 0.15;
  double min_watch_coverage = 0.9;
  double under_lip_look = 0.0;
  double refused_look_turn = 30.0;
  double max_up_error = machine::RegistrationParams().max_up_error_rad * 180.0 / M_PI;

  template <class A>
  void describe(A& a) {
    a.required_text("model", model, {},
                    "machine model P_O: a .pcd/.ply path (geometry in <model>.yaml beside it; `crease model` writes both), or a "
                    "name under share/crease/models (sim_machine: the simulated machine, built with crease)");
    a.text(
        "start", start, {"auto", "cold", "warm", "known_pose"},
        "auto: known_pose when the cloud has a camera pose and the model an X_WM, else warm after an accepted frame, else cold");
    a.text("global_method", global_method, {"plane_opening", "plane_template", "fpfh_scp"},
           "cold start: plane_opening (front plane + door opening, then the roll by coarse ICP), plane_template (front plane, "
           "then roll and in-plane shift by matching height classes) or fpfh_scp (the paper's FPFH + SampleConsensusPrerejective)");
    a.integer("roll_steps", roll_steps, 4, 720, "plane_opening, plane_template: roll hypotheses about the front normal");
    a.boolean("template_fallback", template_fallback,
              "plane_opening: when no opening hypothesis is accepted (drum full of cloth, rim out of view), run plane_template");
    a.real("feature_voxel", feature_voxel, "m", 0.003, 0.1, "global step: voxel size of the feature points");
    a.real("normal_radius", normal_radius, "m", 0.005, 0.2, "global step: normal neighbourhood radius");
    a.real("feature_radius", feature_radius, "m", 0.01, 0.5,
           "FPFH support radius (the paper's 2.5 cm fails on a planar front: method.md)");
    a.integer("global_iterations", global_iterations, 100, 1000000, "SampleConsensusPrerejective iterations");
    a.integer("correspondence_randomness", correspondence_randomness, 1, 20, "SCP: choose among this many most similar features");
    a.real("similarity_threshold", similarity_threshold, "", 0.0, 0.99, "SCP prerejection: polygon edge-length similarity");
    a.real("global_inlier_distance", global_inlier_distance, "m", 0.001, 0.2, "SCP inlier distance");
    a.real("global_inlier_fraction", global_inlier_fraction, "", 0.01, 1.0, "SCP: accept a hypothesis with this inlier fraction");
    a.real("icp_voxel", icp_voxel, "m", 0.002, 0.05, "ICP: voxel size of the scene points");
    a.integer("icp_iterations", icp_iterations, 1, 200, "ICP iterations");
    a.real("icp_start_distance", icp_start_distance, "m", 0.002, 0.5, "ICP correspondence gate at the first iteration");
    a.real("icp_end_distance", icp_end_distance, "m", 0.001, 0.5, "ICP correspondence gate at the last iteration");
    a.real("robust_scale", robust_scale, "m", 0.0005, 0.1, "ICP: Cauchy weight scale of the point-to-plane residuals");
    a.real("inlier_distance", inlier_distance, "m", 0.001, 0.1, "fitness: scene points this close to the model are inliers");
    a.real("min_fitness", min_fitness, "", 0.0, 1.0, "registration accepted from this inlier fraction");
    a.real("max_rmse", max_rmse, "m", 0.0005, 0.1, "registration accepted up to this inlier RMSE");
    a.real("resolution", resolution, "m", 0.001, 0.05, "difference map: cell size on the front plane");
    a.integer("tolerance_cells", tolerance_cells, 0, 10, "difference map: model height = max over this many cells around");
    a.real("threshold", threshold, "m", 0.001, 0.5,
           "difference map: a point this far in front of the model differs (the paper's user threshold)");
    a.real("inside_margin", inside_margin, "m", 0.0, 0.5,
           "points deeper than this behind the front are inside the drum: not misplaced");
    a.boolean("bore_inside", bore_inside,
              "beyond the paper: cloth lying in the door ring's bore (within the opening's radius, lower than the ring's face "
              "measured on the model) is in the machine, not misplaced: the door's glass bowl pushes it into the drum as the "
              "door closes. false = the paper: all that lies threshold in front of the front differs");
    a.integer("min_component_points", min_component_points, 1, 100000, "smaller blobs of differing pixels are noise");
    a.real("view_threshold", view_threshold, "m", 0.0, 0.5,
           "beyond the paper, the view check: the aligned model as the camera sees it; on the front outside the door "
           "opening, a point this much nearer the camera than the model's surface along its ray is misplaced (cloth "
           "hanging down the door ring's outer side, within the height of the ring's column on the front plane). 0 = off");
    a.real("reflectance_contrast", reflectance_contrast, "", 0.0, 0.9,
           "view check: a point on the model's surface whose intensity is off the model's reflectance there by more than "
           "this fraction (darker or brighter, after one gain per view) is misplaced (cloth lying flat on the panel); needs "
           "a model with reflectance (crease model from captures with intensity) and a cloud with intensity. 0 = off");
    a.integer("view_min_points", view_min_points, 1, 100000, "view check: smaller blobs are not cloth");
    a.real("max_distance", max_distance, "m", 0.01, 5.0,
           "difference map: points farther than this from every model point are unmodelled, not compared");
    a.integer("icp_max_points", icp_max_points, 100, 1000000,
              "ICP: at most this many scene points (evenly strided after the voxel grid)");
    a.integer("min_points", min_points, 1, 1000000, "fewer misplaced points than this = nothing to recover");
    a.real("watch_below", watch_below, "m", 0.0, 0.6,
           "nothing to recover only if the view shows the front this far below the door opening (where a cloth over the lip "
           "hangs), else look again, pitched down; 0 = never look again");
    a.real("min_watch_coverage", min_watch_coverage, "", 0.0, 1.0,
           "fraction of that band (2 cm cells, the opening's width) that must hold scene points");
    a.real("under_lip_look", under_lip_look, "m", 0.0, 0.3,
           "nothing to recover only if the camera has looked from below the door ring's lower edge: from above it, the ring "
           "hides the panel right under its lip (and its silhouette band is left out), where a drape over the lip lies. "
           "Else look again from this far below that edge, at the same distance from the front, turned toward the panel "
           "under the lip; 0 = never (the paper's single view)");
    a.real("max_up_error", max_up_error, "deg", 0.0, 90.0,
           "cold start with the camera pose known: a fit whose machine up is this far off the world's is refused (a view of "
           "floor, panel and the ring's lower lip also fits the model upside down); 0 = no check");
    a.real("refused_look_turn", refused_look_turn, "deg", 0.0, 60.0,
           "a refused registration looks again, the camera turned (at most this far) toward the door opening of the best "
           "refused fit; 0 = never. From a file or a fixed camera the frame ends registration_failed");
  }
};
}  // namespace

class DrumRegistration final : public Stage {
 public:
  static PluginInfo info() {
    return {"drum_registration",
            PluginKind::segmenter,
            "Registers the machine model (FPFH + SampleConsensusPrerejective, point-to-plane ICP; known-pose and warm starts) "
            "and keeps the points that differ from it: the cloth left hanging out of the drum",
            {port<Cloud>("cloud", "organised scene cloud (its X_WS, when set, is the camera pose from the robot)")},
            {port<PointMask>("inside", "the misplaced points: in front of the aligned model by more than threshold"),
             port<Plane>("plane", "reference plane: the machine front of the aligned model, normal toward the camera"),
             port<ScalarField>("height", "height of every misplaced point above the machine front (m); NaN elsewhere"),
             port<PointMask>("cloth", "the misplaced points (for region selectors)"),
             port<ScalarField>("difference", "difference map: scene minus model height on the front plane (m); NaN where not compared"),
             port<Transform>("X_CM", "the machine model M in the camera frame"),
             port<Transform>("drum", "drum frame in the camera: origin = drum centre, z = drum axis into the drum"),
             port<Polygon>("opening", "the door opening's edge on the machine front (the model's opening radius), camera frame"),
             port<Report>("registration", "mode (cold, warm, known_pose), fitness, rmse_m, fell_back, times of features, global step, ICP, difference map")},
            crease::param_specs<Params>()};
  }

  void configure(const ParamValues& p) override {
    const Params params = crease::read_params<Params>(p);
    machine::RegistrationParams r;
    r.global_method = params.global_method;
    r.roll_steps = static_cast<int>(params.roll_steps);
    r.template_fallback = params.template_fallback;
    r.feature_voxel_m = params.feature_voxel;
    r.normal_radius_m = params.normal_radius;
    r.feature_radius_m = params.feature_radius;
    r.global_iterations = static_cast<int>(params.global_iterations);
    r.correspondence_randomness = static_cast<int>(params.correspondence_randomness);
    r.similarity_threshold = params.similarity_threshold;
    r.global_inlier_distance_m = params.global_inlier_distance;
    r.global_inlier_fraction = params.global_inlier_fraction;
    r.icp_voxel_m = params.icp_voxel;
    r.icp_iterations = static_cast<int>(params.icp_iterations);
    r.icp_max_points = static_cast<int>(params.icp_max_points);
    r.icp_start_distance_m = params.icp_start_distance;
    r.icp_end_distance_m = params.icp_end_distance;
    r.inlier_distance_m = params.inlier_distance;
    r.robust_scale_m = params.robust_scale;
    r.min_fitness = params.min_fitness;
    r.max_rmse_m = params.max_rmse;
    r.max_up_error_rad = params.max_up_error * M_PI / 180.0;
    if (r.icp_end_distance_m > r.icp_start_distance_m) throw Error("icp_end_distance must not exceed icp_start_distance");
    if (r.feature_radius_m <= r.normal_radius_m) throw Error("feature_radius must exceed normal_radius (FPFH needs a wider support than the normals)");
    diff_.resolution_m = params.resolution;
    diff_.tolerance_cells = static_cast<int>(params.tolerance_cells);
    diff_.threshold_m = params.threshold;
    diff_.inside_margin_m = params.inside_margin;
    diff_.bore_inside = params.bore_inside;
    diff_.min_component_points = static_cast<int>(params.min_component_points);
    diff_.max_distance_m = params.max_distance;
    diff_.view_threshold_m = params.view_threshold;
    diff_.reflectance_contrast = params.reflectance_contrast;
    diff_.view_min_points = static_cast<int>(params.view_min_points);
    min_points_ = static_cast<std::size_t>(params.min_points);
    watch_below_ = params.watch_below;
    min_watch_coverage_ = params.min_watch_coverage;
    under_lip_look_ = params.under_lip_look;
    refused_look_turn_rad_ = params.refused_look_turn * M_PI / 180.0;
    start_ = params.start;
    registrar_ = std::make_unique<machine::Registrar>(machine::load_model(machine::find_model(params.model)), r);
    if (start_ == "known_pose" && !registrar_->model().X_WM)
      throw Error("start: known_pose needs the model's pose in the world (X_WM in " + machine::sidecar_path(params.model) + ")");
    if (diff_.reflectance_contrast > 0 && !registrar_->has_reflectance())
      throw Error("reflectance_contrast: the machine model '" + registrar_->model().path +
                  "' has no reflectance (its intensity field is empty or zero); rebuild it with `crease model` from captures that "
                  "carry intensity, or set reflectance_contrast: 0");
  }

  void process(StageContext& ctx) override {
    const Cloud& c = ctx.input<Cloud>("cloud");
    if (!c.organized()) throw InputError("drum_registration needs an organised cloud (got " + std::to_string(c.width) + " x " + std::to_string(c.height) + ")");
    const auto& model = registrar_->model();
    if (c.count_valid() < 500)
      throw InputError("cloud '" + c.origin + "' has " + std::to_string(c.count_valid()) + " valid points: too few to register the machine");
    const bool can_known = c.X_WS && model.X_WM;
    std::optional<Eigen::Isometry3d> start_pose;
    std::string mode = "cold";
    if ((start_ == "auto" || start_ == "known_pose") && can_known) {
      start_pose = c.X_WS->inverse() * *model.X_WM;
      mode = "known_pose";
    } else if (start_ == "known_pose") {
      throw InputError("start: known_pose, but cloud '" + c.origin + "' carries no camera pose (X_WS)");
    } else if ((start_ == "auto" || start_ == "warm") && last_) {
      start_pose = *last_;
      mode = "warm";
    }
    const auto t0 = std::chrono::steady_clock::now();
    machine::RegistrationResult reg = start_pose ? registrar_->refine_or_cold(c, *start_pose, mode) : registrar_->cold(c);
    const double reg_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    Report rep;
    rep.set_text("mode", reg.mode);
    rep.set("fitness", reg.fitness);
    rep.set("rmse_m", reg.rmse_m);
    rep.set("accepted", reg.ok ? 1 : 0);
    rep.set("fell_back", reg.fell_back ? 1 : 0);
    rep.set("see_through", reg.see_through);
    rep.set("in_front", reg.in_front);
    rep.set("front_fitness", reg.front_fitness);
    rep.set("scene_points", reg.scene_points);
    rep.set("features_ms", reg.features_ms);
    rep.set("global_ms", reg.global_ms);
    rep.set("icp_ms", reg.icp_ms);
    rep.set("registration_ms", reg_ms);
    if (!reg.reason.empty()) rep.set_text("note", reg.reason);
    auto K = estimate_pinhole(c);
    if (ctx.debug() && K) {
      cv::Mat before = vis::depth_image(c), after = vis::depth_image(c);
      if (start_pose) draw_model(before, *K, model, *start_pose, {0, 140, 255});
      draw_model(after, *K, model, reg.X_CM, reg.ok ? cv::Scalar(60, 220, 60) : cv::Scalar(40, 40, 230));
      cv::Mat both;
      cv::hconcat(before, after, both);
      cv::putText(both, "start (" + mode + ")", {6, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 1, cv::LINE_AA);
      cv::putText(both, "after ICP (" + reg.mode + "), fitness " + std::to_string(reg.fitness).substr(0, 4), {before.cols + 6, 16},
                  cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 1, cv::LINE_AA);
      vis::save_png(ctx.debug_path("registration.png"), both);
    }
    if (!reg.ok) {
      last_.reset();
      const std::string failed = "the machine model was not registered: " + reg.reason;
      if (const auto look = machine::look_toward_opening(model, reg, refused_look_turn_rad_)) {
        rep.set("look_turn_deg", look->turn_rad * 180.0 / M_PI);
        ctx.output("registration", std::move(rep));
        return ctx.end_frame_or_look_again("registration_failed", failed + "; looking again, turned " +
                                               std::to_string(static_cast<int>(std::lround(look->turn_rad * 180.0 / M_PI))) +
                                               " deg toward the door opening of the best refused fit", look->X_SN);
      }
      ctx.output("registration", std::move(rep));
      return ctx.end_frame("registration_failed", failed);
    }
    last_ = reg.X_CM;
    const auto t1 = std::chrono::steady_clock::now();
    machine::Difference d = registrar_->difference(c, reg.X_CM, diff_);
    rep.set("difference_ms", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count());
    rep.set("misplaced_points", static_cast<double>(d.misplaced_count));
    if (diff_.bore_inside) {
      rep.set("bore_points", static_cast<double>(d.in_bore));
      rep.set("ring_face_height_m", registrar_->ring_face_height());
    }
    if (diff_.view_threshold_m > 0 || diff_.reflectance_contrast > 0) {
      rep.set("view_compared", static_cast<double>(d.view_compared));
      rep.set("view_points", static_cast<double>(d.view_misplaced));
    }
    ScalarField height, difference;
    height.unit = difference.unit = "m";
    height.values.assign(c.size(), std::numeric_limits<float>::quiet_NaN());
    for (std::size_t i = 0; i < c.size(); ++i)
      if (d.misplaced[i]) height.values[i] = static_cast<float>(d.front_C.signed_distance(c.points[i].cast<double>()));
    difference.values = d.difference;
    PointMask mask;
    mask.values = d.misplaced;
    const Transform drum = drum_frame(model, reg.X_CM);
    if (ctx.debug() && K) {
      vis::save_png(ctx.debug_path("difference.png"), vis::field_image(c, d.difference, -0.05f, 0.15f));
      cv::Mat img = vis::mask_image(c, d.misplaced, {0, 140, 255});
      draw_model(img, *K, model, reg.X_CM, {60, 220, 60});
      const Eigen::Vector3d dc = drum.origin(), oc = reg.X_CM * model.opening_centre;
      if (dc.z() > 0.05 && oc.z() > 0.05) {
        cv::circle(img, vis::to_pixel(*K, dc), 6, {255, 0, 255}, 2);
        cv::line(img, vis::to_pixel(*K, oc), vis::to_pixel(*K, dc), {255, 0, 255}, 2);
      }
      vis::save_png(ctx.debug_path("misplaced.png"), img);
      if (!d.view_class.empty()) vis::save_png(ctx.debug_path("view_check.png"), view_check_image(c, d.view_class));
    }
    std::optional<Look> look, under_lip;
    if (d.misplaced_count < min_points_ && watch_below_ > 0 && K) {
      double coverage = -1;
      look = look_lower(c, *K, model, reg.X_CM, d.front_C, coverage);
      if (coverage >= 0) rep.set("watch_coverage", coverage);
    }
    if (d.misplaced_count < min_points_ && !look && under_lip_look_ > 0) {
      under_lip = look_under_lip(c, model, reg.X_CM, d.front_C);
      if (under_lip) rep.set("under_lip_drop_m", under_lip->drop_m);
    }
    ctx.output("inside", mask);
    ctx.output("cloth", std::move(mask));
    ctx.output("plane", d.front_C);
    ctx.output("height", std::move(height));
    ctx.output("difference", std::move(difference));
    ctx.output("X_CM", make_transform(reg.X_CM, "machine"));
    ctx.output("drum", drum);
    ctx.output("opening", opening_edge(model, reg.X_CM));
    ctx.output("registration", std::move(rep));
    if (d.misplaced_count >= min_points_) return;
    const std::string nothing = "no cloth out of place: " + std::to_string(d.misplaced_count) + " points lie more than " +
                                std::to_string(static_cast<int>(diff_.threshold_m * 1000)) + " mm in front of the machine model" +
                                (d.in_bore > 0 ? " (and " + std::to_string(d.in_bore) + " in the door ring's bore, inside)" : "");
    if (look) {
      last_ = look->X_SN.inverse() * reg.X_CM;  // a warm start for the next view
      return ctx.look_again(look->X_SN, nothing + ", but only " + std::to_string(static_cast<int>(100 * look->coverage)) +
                                              "% of the front " + std::to_string(static_cast<int>(100 * watch_below_)) +
                                              " cm below the door opening is in view: looking again, " +
                                            std::to_string(static_cast<int>(std::lround(look->pitch_deg))) + " deg lower");
    }
    if (under_lip) {
      last_ = under_lip->X_SN.inverse() * reg.X_CM;
      // A camera that cannot move (a file, a recording) keeps the verdict of the view it has.
      return ctx.end_frame_or_look_again("nothing_to_recover",
                                         nothing + "; the camera is above the door ring's lower edge, where the ring hides the "
                                                   "panel under its lip: looking again from " +
                                             std::to_string(static_cast<int>(std::lround(100 * under_lip->drop_m))) + " cm lower",
                                         under_lip->X_SN);
    }
    ctx.end_frame("nothing_to_recover", nothing);
  }

 private:
  // The view check's verdicts over the depth image: left out on the model's silhouette blue,
  // agreeing grey, nearer than the model orange, off its reflectance yellow, flagged by the
  // height test red, misplaced by the view magenta; uncompared pixels keep the depth.
  static cv::Mat view_check_image(const Cloud& c, const std::vector<std::uint8_t>& cls) {
    constexpr int scale = 3;
    cv::Mat img = vis::depth_image(c, scale);
    const cv::Vec3b colours[] = {{0, 0, 0}, {255, 90, 40}, {150, 150, 150}, {0, 140, 255}, {0, 230, 255}, {30, 30, 220}, {230, 40, 230}};
    for (std::size_t i = 0; i < cls.size() && i < c.size(); ++i) {
      if (cls[i] == 0 || cls[i] >= sizeof colours / sizeof colours[0]) continue;
      const int r = static_cast<int>(i / c.width) * scale, col = static_cast<int>(i % c.width) * scale;
      img(cv::Rect(col, r, scale, scale)).setTo(cv::Scalar(colours[cls[i]][0], colours[cls[i]][1], colours[cls[i]][2]));
    }
    return img;
  }
  struct Look {
    Eigen::Isometry3d X_SN;  // the new camera frame in the current one
    double coverage = 0, pitch_deg = 0, drop_m = 0;
  };
  // The world's down on the front plane, in the camera frame (the camera pose, or the model's
  // pose in the world); nullopt when neither is known or the front lies nearly flat.
  static std::optional<Eigen::Vector3d> down_on_front(const Cloud& c, const machine::MachineModel& model, const Eigen::Isometry3d& X_CM,
                                                      const Plane& front_C) {
    std::optional<Eigen::Vector3d> up_C;
    if (c.X_WS) up_C = c.X_WS->linear().transpose() * Eigen::Vector3d::UnitZ();
    else if (model.X_WM) up_C = X_CM.linear() * model.X_WM->linear().transpose() * Eigen::Vector3d::UnitZ();
    if (!up_C) return std::nullopt;
    const Eigen::Vector3d n = front_C.normal.normalized();
    Eigen::Vector3d down = -(*up_C - up_C->dot(n) * n);
    if (down.norm() < 0.5) return std::nullopt;
    return down.normalized();
  }
  // The look under the lip. From a camera above the door ring's lower edge the ring's front hides
  // the panel right under it, and what shows of it lies on the ring's silhouette, which the view
  // check leaves out: a cloth draped over the lower lip and down the panel is not seen (seeds
  // 420-434 of the 0.36 m cell: 3-530 of its pixels in view, 80-100% of them on the silhouette).
  // The ring's lower edge and lip come from the model itself (its points proud of the front,
  // straight under the opening centre). The camera moves along the front's down until it is
  // under_lip_look below that edge, at the same distance from the front, and turns (the least
  // rotation) to look at the panel 3 cm under the edge. None when the camera is below it already.
  std::optional<Look> look_under_lip(const Cloud& c, const machine::MachineModel& model, const Eigen::Isometry3d& X_CM,
                                     const Plane& front_C) const {
    const auto down = down_on_front(c, model, X_CM, front_C);
    if (!down) return std::nullopt;
    const Eigen::Vector3d n = front_C.normal.normalized(), side = n.cross(*down);
    const Eigen::Vector3d o = X_CM * model.opening_centre;
    std::vector<double> below;  // how far under the opening centre each proud model point lies
    for (const auto& m : model.points) {
      const Eigen::Vector3d e = X_CM * m.cast<double>() - o;
      const double t = e.dot(*down);
      if (e.dot(n) > 0.02 && std::abs(e.dot(side)) < 0.03 && t > 0 && t < model.opening_radius_m + 0.1) below.push_back(t);
    }
    if (below.size() < 20) return std::nullopt;  // no ring standing proud under the opening
    // The 95th percentile, not the farthest: a model fused from a time-of-flight camera keeps a
    // few mixed pixels under the lip that carving did not remove.
    const auto q = below.begin() + static_cast<std::ptrdiff_t>(below.size() * 95 / 100);
    std::nth_element(below.begin(), q, below.end());
    const double edge = *q;
    const double camera = (-o).dot(*down);  // the camera (the frame's origin) along down, from the opening centre
    if (camera >= edge + 0.5 * under_lip_look_) return std::nullopt;
    Look look;
    look.drop_m = edge + under_lip_look_ - camera;
    const Eigen::Vector3d position = *down * look.drop_m, aim = o + *down * (edge + 0.03);
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ(), d = (aim - position).normalized();
    look.X_SN = Eigen::Isometry3d::Identity();
    const double angle = std::acos(std::clamp(z.dot(d), -1.0, 1.0));
    if (angle > 1e-6) look.X_SN.linear() = Eigen::AngleAxisd(angle, z.cross(d).normalized()).toRotationMatrix();
    look.X_SN.translation() = position;
    look.pitch_deg = angle * 180.0 / M_PI;
    return look;
  }
  // The band of the front under the door opening where a cloth left over the lip hangs: as wide
  // as the opening, from 3 cm under the door ring down to watch_below. If too few of its cells
  // hold a scene point (on the panel, or anything in front of it), the view does not show it;
  // returns the pitch that brings the band's lower edge 3 deg inside the image. Down is the
  // world's (the camera pose, or the model's pose in the world); with neither, never.
  std::optional<Look> look_lower(const Cloud& c, const Pinhole& K, const machine::MachineModel& model, const Eigen::Isometry3d& X_CM,
                                 const Plane& front_C, double& coverage) const {
    const auto down_C = down_on_front(c, model, X_CM, front_C);
    if (!down_C) return std::nullopt;  // no world, or the front lies nearly flat: no "below"
    const Eigen::Vector3d n = front_C.normal.normalized(), down = *down_C;
    const Eigen::Vector3d side = n.cross(down);
    const Eigen::Vector3d o = X_CM * model.opening_centre;
    const double r = model.opening_radius_m, top = r + 0.03, bottom = r + watch_below_, cell = 0.02;
    if (bottom <= top) return std::nullopt;
    const int ns = static_cast<int>(std::ceil(2 * r / cell)), nt = static_cast<int>(std::ceil((bottom - top) / cell));
    std::vector<char> seen(static_cast<std::size_t>(ns * nt), 0);
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!c.valid(i)) continue;
      const Eigen::Vector3d e = c.points[i].cast<double>() - o;
      const double h = e.dot(n), u = e.dot(side) + r, t = e.dot(down) - top;
      if (h < -0.03 || h > 0.6 || u < 0 || t < 0) continue;
      const int iu = static_cast<int>(u / cell), it = static_cast<int>(t / cell);
      if (iu < ns && it < nt) seen[static_cast<std::size_t>(it * ns + iu)] = 1;
    }
    coverage = static_cast<double>(std::count(seen.begin(), seen.end(), 1)) / static_cast<double>(seen.size());
    if (coverage >= min_watch_coverage_) return std::nullopt;
    // The band's lower edge, below the opening centre, against the image's lower edge (y down).
    const Eigen::Vector3d b = o + down * bottom;
    if (b.z() <= 0.05) return std::nullopt;
    const double edge = std::atan2(K.height - 1 - K.cy, K.fy) - 3.0 * M_PI / 180.0;
    const double pitch = std::atan2(b.y(), b.z()) - edge;
    if (pitch < 2.0 * M_PI / 180.0) return std::nullopt;  // in the image already: hidden, not out of view
    Look look;
    look.coverage = coverage;
    look.pitch_deg = std::min(pitch, 30.0 * M_PI / 180.0) * 180.0 / M_PI;
    look.X_SN = Eigen::Isometry3d::Identity();
    look.X_SN.linear() = Eigen::AngleAxisd(-look.pitch_deg * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
    return look;
  }
  double watch_below_ = 0.15, min_watch_coverage_ = 0.9, under_lip_look_ = 0, refused_look_turn_rad_ = 30.0 * M_PI / 180.0;
  std::unique_ptr<machine::Registrar> registrar_;
  machine::DifferenceParams diff_;
  std::size_t min_points_ = 80;
  std::string start_;
  std::optional<Eigen::Isometry3d> last_;
};

CREASE_PLUGIN(DrumRegistration)
