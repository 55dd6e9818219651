// The bin-picking plugins, loaded through the real registry, on synthetic scenes the tests
// build (with known ridges), and on the real PicoFlexx recordings when they are available.
#include "cloud_io.hpp"

#include <crease/perception/organized.hpp>
#include <crease/perception/surface.hpp>
#include <crease/perception/synthetic_scene.hpp>
#include <crease/geometry.hpp>
#include <crease/hardware.hpp>
#include <crease/pipeline.hpp>
#include <crease/reference.hpp>
#include <fstream>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <pcl/features/integral_image_normal.h>
#include <pcl/point_types.h>

#include <cstdlib>
#include <filesystem>

namespace fs = std::filesystem;
using namespace crease;

namespace {
Registry& registry() {
  static Registry r({CREASE_PLUGIN_DIR});
  return r;
}
std::string pipeline(const std::string& n) { return n.front() == '/' ? n : std::string(CREASE_SOURCE_DIR) + "/pipelines/" + n; }

struct Outcome {
  PipelineSpec spec;
  Frame frame;
};
Outcome run_on(const Cloud& cloud, const std::string& descriptor = "bin_picking.yaml") {
  static int counter = 0;
  fs::path f = fs::temp_directory_path() / ("crease_perc_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".pcd");
  io::write_pcd(f.string(), cloud);
  LoadOptions lo;
  lo.input_override = f.string();
  Outcome o{load_pipeline(pipeline(descriptor), registry(), lo), {}};
  Pipeline p(o.spec);
  EXPECT_TRUE(p.next(o.frame));
  // CREASE_TEST_DEBUG_DIR=dir writes every stage's debug pictures there (for a person to look).
  std::string dbg;
  if (const char* d = std::getenv("CREASE_TEST_DEBUG_DIR")) {
    dbg = (fs::path(d) / std::to_string(counter)).string();
    fs::create_directories(dbg);
  }
  p.process(o.frame, dbg);
  fs::remove(f);
  return o;
}

synthetic::SceneParams ridge_scene(double yaw) {
  synthetic::SceneParams p;
  p.bin_yaw_rad = yaw;
  p.camera_height_m = 0.62;
  p.bin_length_m = 0.42;
  p.bin_width_m = 0.32;
  p.cloth_half_extent = {0.16, 0.12};
  p.seed = 3;
  return p;
}

double distance_to_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Plane& pl) {
  Eigen::Vector3d pa = pl.project(a), pb = pl.project(b), pp = pl.project(p);
  double t = std::clamp((pp - pa).dot(pb - pa) / (pb - pa).squaredNorm(), 0.0, 1.0);
  return (pp - (pa + t * (pb - pa))).norm();
}
}  // namespace

TEST(BinSegmenter, FindsTheBinAtSeveralYaws) {
  for (double yaw : {0.0, 0.35, 0.8, 1.3, -0.6}) {
    auto p = ridge_scene(yaw);
    p.random_ridges = 2;
    auto s = synthetic::render(p);
    auto o = run_on(s.cloud, "segment_only.yaml");
    ASSERT_EQ(o.frame.status, "ok") << "yaw " << yaw << ": " << o.frame.reason;
    const Plane& pl = o.frame.get<Plane>("segment.plane");
    // The floor plane's normal is the world's up, seen from the camera.
    Eigen::Vector3d up_c = s.X_WC.linear().transpose() * Eigen::Vector3d::UnitZ();
    EXPECT_GT(pl.normal.dot(up_c), std::cos(2.0 * M_PI / 180)) << "yaw " << yaw;
    // The floor lies at the bin floor's height (world z = floor thickness).
    Eigen::Vector3d floor_point_c = s.X_WC.inverse() * Eigen::Vector3d(0, 0, s.floor_z_world);
    EXPECT_NEAR(pl.signed_distance(floor_point_c), 0.0, 0.01) << "yaw " << yaw;
    // The contour's long side is the bin's length along its yaw (mod pi).
    const auto& v = o.frame.get<Polygon>("segment.contour").vertices;
    ASSERT_EQ(v.size(), 4u);
    Eigen::Vector3d e0 = v[1] - v[0], e1 = v[2] - v[1];
    Eigen::Vector3d longer = e0.norm() > e1.norm() ? e0 : e1;
    EXPECT_NEAR(longer.norm(), p.bin_length_m + 2 * p.wall_m, 0.03) << "yaw " << yaw;
    Eigen::Vector3d bin_x_c = s.X_WC.linear().transpose() * (s.X_WB.linear() * Eigen::Vector3d::UnitX());
    EXPECT_GT(std::abs(longer.normalized().dot(bin_x_c)), std::cos(4.0 * M_PI / 180)) << "yaw " << yaw;
    EXPECT_GT(o.frame.get<PointMask>("segment.inside").count(), 2000u);
  }
}

TEST(BinSegmenter, RejectsASceneWithoutABin) {
  auto p = ridge_scene(0.0);
  p.with_bin = false;
  p.random_ridges = 3;
  auto o = run_on(synthetic::render(p).cloud, "segment_only.yaml");
  EXPECT_EQ(o.frame.status, "no_bin");
  EXPECT_NE(o.frame.reason.find("no bin found"), std::string::npos);
}

TEST(BinSegmenter, EmptyBinIsNothingToGrasp) {
  auto p = ridge_scene(0.4);
  p.with_cloth = false;
  auto o = run_on(synthetic::render(p).cloud);
  EXPECT_EQ(o.frame.status, "nothing_to_grasp");
  EXPECT_EQ(o.frame.ended_by, "segment");
}

TEST(BinPicking, SingleRidgeGivesOnePathAlongIt) {
  for (double angle : {0.3, 1.2, 2.4}) {
    auto p = ridge_scene(0.25);
    p.ridges = {{Eigen::Vector2d(0.01, -0.01), angle, 0.18, 0.04, 0.012}};
    auto s = synthetic::render(p);
    auto o = run_on(s.cloud);
    ASSERT_EQ(o.frame.status, "ok") << "angle " << angle << ": " << o.frame.reason;
    EXPECT_EQ(o.frame.get<SplineSet>("paths.splines").splines.size(), 1u) << "angle " << angle;
    const auto& g = o.frame.get<GraspPose>("select.grasp");
    const Plane& pl = o.frame.get<Plane>("segment.plane");
    auto [a, b] = s.crest_segments_camera[0];
    Eigen::Vector3d crest = pl.project(b) - pl.project(a);
    double cosang = std::abs(g.sliding_axis().dot(crest.normalized()));
    EXPECT_GT(cosang, std::cos(10.0 * M_PI / 180)) << "angle " << angle << ": sliding axis off by "
                                                   << std::acos(std::min(1.0, cosang)) * 180 / M_PI << " deg";
    EXPECT_LT(distance_to_segment(g.position, a, b, pl), 0.01) << "angle " << angle;
    EXPECT_NEAR(g.rotation.determinant(), 1.0, 1e-9);
    // A 4 cm crest 1.2 cm wide falls away across the jaws: far above the crest check's 40/m.
    EXPECT_GT(g.crest_curvature_per_m, 60.0) << "angle " << angle;
  }
}

TEST(BinPicking, TwoSeparatedRidgesGiveTwoPaths) {
  auto p = ridge_scene(0.1);
  p.ridges = {{Eigen::Vector2d(0.0, -0.06), 0.1, 0.18, 0.04, 0.012}, {Eigen::Vector2d(0.0, 0.06), 0.2, 0.18, 0.035, 0.012}};
  auto o = run_on(synthetic::render(p).cloud);
  ASSERT_EQ(o.frame.status, "ok") << o.frame.reason;
  EXPECT_EQ(o.frame.get<SplineSet>("paths.splines").splines.size(), 2u);
}

// Beyond the paper: the highest candidate lies on a ridge against the bin wall, where the open
// jaws (closing across the ridge, toward the wall) would land on the rim. The default pipeline
// takes the lower ridge in the middle; the paper's rule alone (avoid_walls off) takes the wall one.
TEST(BinPicking, JawsThatWouldHitTheWallAreAvoided) {
  auto p = ridge_scene(0.0);
  p.cloth_half_extent = {0.20, 0.15};
  p.ridges = {{Eigen::Vector2d(0.175, 0.0), M_PI / 2, 0.16, 0.05, 0.012}, {Eigen::Vector2d(-0.03, 0.0), M_PI / 2, 0.16, 0.03, 0.012}};
  p.random_ridges = 0;
  const auto s = synthetic::render(p);
  auto grasp_x = [&](const std::string& descriptor) {
    auto o = run_on(s.cloud, descriptor);
    EXPECT_EQ(o.frame.status, "ok") << o.frame.reason;
    if (!o.frame.has("select.grasp")) return std::nan("");
    const auto& g = o.frame.get<GraspPose>("select.grasp");
    // Which crest is it on: the distance to each crest segment in the floor plane.
    const Plane& pl = o.frame.get<Plane>("segment.plane");
    const double to_wall = distance_to_segment(g.position, s.crest_segments_camera[0].first, s.crest_segments_camera[0].second, pl);
    const double to_middle = distance_to_segment(g.position, s.crest_segments_camera[1].first, s.crest_segments_camera[1].second, pl);
    return to_wall < to_middle ? 1.0 : 0.0;
  };
  EXPECT_EQ(grasp_x("bin_picking.yaml"), 0.0) << "the default pipeline must leave the ridge against the wall";
  EXPECT_EQ(grasp_x("baselines/paper_as_published.yaml"), 1.0) << "the paper's rule alone takes the highest ridge";
}

// highest_above_floor on hand-made candidates (no walls given: plane and rim not connected),
// with `set` over its defaults and the camera at X_WS when given: the ranked heights, best first.
std::vector<double> highest_above_floor_ranks(const PoseList& poses, const std::map<std::string, ParamValue>& set,
                                              const std::optional<Eigen::Isometry3d>& X_WS = std::nullopt,
                                              const std::optional<Cloud>& view = std::nullopt) {
  const auto& plugin = registry().load("highest_above_floor");
  auto stage = plugin.create_stage();
  ParamValues p = ParamValues::defaults(plugin.info.params);
  for (const auto& [k, v] : set) p.set(k, v);
  stage->configure(p);
  Frame frame;
  Cloud cloud;
  cloud.points = {Eigen::Vector3f(0, 0, 0.6f)};
  cloud.width = 1, cloud.height = 1;
  if (view) cloud = *view;
  cloud.X_WS = X_WS;
  frame.put("cloud", cloud);
  frame.put("poses", poses);
  StageBinding b;
  b.stage_id = "select";
  b.plugin = "highest_above_floor";
  b.inputs = {{"cloud", {"cloud", PortType::cloud}},
              {"poses", {"poses", PortType::pose_list}},
              {"plane", {"", PortType::plane}},  // optional, not connected: no wall check
              {"contour", {"", PortType::polygon}}};
  b.outputs = {{"grasp", {"select.grasp", PortType::grasp}}, {"ranked", {"select.ranked", PortType::pose_list}}};
  StageContext ctx(frame, b, "");
  stage->process(ctx);
  std::vector<double> h;
  for (const auto& g : frame.get<PoseList>("select.ranked").poses) h.push_back(g.height_above_floor_m);
  EXPECT_EQ(frame.get<GraspPose>("select.grasp").height_above_floor_m, h.front()) << "the chosen one is ranked first";
  return h;
}

// Known answers on hand-made candidates (no walls given): with min_crest_curvature 40/m the
// candidates whose cloth curves down across the jaws by 40/m or more come first, by height, then
// the flatter ones and the unmeasured (NaN), by height; at 0 (the default) the paper's rule alone
// ranks by height.
TEST(BinPicking, FlatTargetsRankAfterCrestsWithTheCrestCheck) {
  GraspPose high_flat, mid_crest, unmeasured, low_crest;
  high_flat.height_above_floor_m = 0.08, high_flat.crest_curvature_per_m = 20;
  unmeasured.height_above_floor_m = 0.07;
  mid_crest.height_above_floor_m = 0.06, mid_crest.crest_curvature_per_m = 80;
  low_crest.height_above_floor_m = 0.03, low_crest.crest_curvature_per_m = 40;
  PoseList poses;
  poses.poses = {low_crest, unmeasured, high_flat, mid_crest};
  auto ranked_heights = [&](const std::map<std::string, ParamValue>& set) { return highest_above_floor_ranks(poses, set); };
  EXPECT_EQ(ranked_heights({{"min_crest_curvature", 40.0}}), (std::vector<double>{0.06, 0.03, 0.08, 0.07}));
  EXPECT_EQ(ranked_heights({}), (std::vector<double>{0.08, 0.07, 0.06, 0.03})) << "off by default: the paper's rule";
}

// A hand-made view (the camera 0.7 m above the floor looking down, a 2 mm grid): a broad low dome
// whose top is 6 cm above the floor (it falls 2.5 mm across the open jaws), a tent-shaped fold
// 5.5 cm high that drops 2 cm on both sides across them (to the flat cloth, 2.5 cm under its
// ridge, under the fingers), a target 5.8 cm high whose sides the camera did not see (a hole), and
// the flat cloth at 3 cm; a candidate on each, the jaws closing along x.
struct DomeAndFold {
  static constexpr double camera_height = 0.7;
  Cloud view;
  PoseList poses;  // the flat cloth (3 cm), the fold (5.5), the hole (5.8), the dome (6)
};
DomeAndFold dome_and_fold() {
  DomeAndFold d;
  constexpr double camera_height = DomeAndFold::camera_height;
  const Eigen::Vector2d dome_at(-0.08, 0.0), fold_at(0.08, 0.0), hole_at(0.0, -0.09);
  auto height = [&](double x, double y) {
    const double dome = 0.06 - 2.0 * (Eigen::Vector2d(x, y) - dome_at).squaredNorm();
    const double fold = std::abs(y - fold_at.y()) < 0.05 ? 0.055 - std::abs(x - fold_at.x()) : 0.0;
    return std::max({0.03, dome, fold});
  };
  d.view.width = 160, d.view.height = 140;
  for (std::uint32_t r = 0; r < d.view.height; ++r)
    for (std::uint32_t c = 0; c < d.view.width; ++c) {
      const double x = -0.16 + 0.002 * c, y = -0.14 + 0.002 * r;
      const bool hole = (Eigen::Vector2d(x, y) - hole_at).norm() < 0.05 && (Eigen::Vector2d(x, y) - hole_at).norm() > 0.01;
      d.view.points.emplace_back(static_cast<float>(x), static_cast<float>(y),
                                 hole ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(camera_height - height(x, y)));
    }
  auto at = [&](const Eigen::Vector2d& xy, double h) {
    GraspPose g = GraspPose::from_axes(Eigen::Vector3d(xy.x(), xy.y(), camera_height - h), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY());
    g.height_above_floor_m = h;
    return g;
  };
  d.poses.poses = {at({0.0, 0.09}, 0.03), at(fold_at, 0.055), at(hole_at, 0.058), at(dome_at, 0.06)};
  return d;
}

// Known answers on the dome and the fold: with fold_within 1 cm the fold comes first, then the
// dome, then the unmeasured target, then the rest by height; with 3 mm the fold is outside the
// window and the dome stays first; at 0 (the default) the paper's rule alone ranks by height.
TEST(BinPicking, AFoldThatDropsOnBothSidesOfTheJawsGoesBeforeAHigherDomeWithTheFoldCheck) {
  const DomeAndFold d = dome_and_fold();
  EXPECT_NEAR(d.poses.poses[0].closing_axis().x(), 1.0, 1e-9) << "the jaws close along x, across the fold";
  auto ranked_heights = [&](const std::map<std::string, ParamValue>& set) { return highest_above_floor_ranks(d.poses, set, std::nullopt, d.view); };
  EXPECT_EQ(ranked_heights({{"fold_within", 0.01}}), (std::vector<double>{0.055, 0.06, 0.058, 0.03}));
  EXPECT_EQ(ranked_heights({{"fold_within", 0.003}}), (std::vector<double>{0.06, 0.058, 0.055, 0.03}));
  EXPECT_EQ(ranked_heights({}), (std::vector<double>{0.06, 0.058, 0.055, 0.03})) << "off by default: the paper's rule";
}

// Known answers on the dome and the fold for the finger check (min_tip_drop): on the dome the
// open fingers (3.5-4.5 cm out across the jaws) land on the cloth 2-3 mm below its top; on the
// fold they fall 2.5 cm, to the flat cloth; at the hole they are not seen; on the flat cloth they
// land at once. With min_tip_drop 1 cm (within 2 cm of the highest) the fold comes first, then the
// rest by height; asking 3 cm (more than the fold gives) or a 3 mm window (the fold 5 mm lower)
// leaves the paper's order; off by default.
TEST(BinPicking, ACandidateWhoseFingersDropFreelyGoesBeforeAHigherOneWhereTheyLand) {
  const DomeAndFold d = dome_and_fold();
  auto ranked_heights = [&](const std::map<std::string, ParamValue>& set) { return highest_above_floor_ranks(d.poses, set, std::nullopt, d.view); };
  const std::vector<double> paper{0.06, 0.058, 0.055, 0.03};
  EXPECT_EQ(ranked_heights({{"min_tip_drop", 0.01}}), (std::vector<double>{0.055, 0.06, 0.058, 0.03}));
  EXPECT_EQ(ranked_heights({{"min_tip_drop", 0.02}, {"tip_drop_within", 0.03}}), (std::vector<double>{0.055, 0.06, 0.058, 0.03}));
  EXPECT_EQ(ranked_heights({{"min_tip_drop", 0.03}}), paper) << "the fold drops 2.5 cm under the fingers, not 3";
  EXPECT_EQ(ranked_heights({{"min_tip_drop", 0.01}, {"tip_drop_within", 0.003}}), paper) << "the fold lies outside the window";
  EXPECT_EQ(ranked_heights({{"min_tip_drop", 0.002}}), (std::vector<double>{0.06, 0.055, 0.058, 0.03}))
      << "the dome's fingers drop 2-3 mm: enough for 2 mm; the hole's are unseen";
  EXPECT_EQ(ranked_heights({}), paper) << "off by default: the paper's rule";
}

// The planner's landing press (grasp_waypoints landing_press_force), known answers on the dome
// and the fold: the open Baxter fingers land 2-3 mm under the dome's top, so that grasp presses
// 10 N; on the fold they fall 2 cm (the finger toward the dome stops on its flank, 3.45 cm above
// the floor, the other on the flat cloth at 3), and it keeps the 2 N press; at the hole the pads' footprints
// are unseen, which counts as landing. The report gives the view's tip drop (the core's
// fingertip_drop_m, the selector's too) and press_force_N, which the task and the judge simulate.
// Off by default: the dome presses 2 N and nothing about the fingers is reported.
TEST(BinPicking, WhereTheViewShowsTheFingersLandingThePlannerPressesHarder) {
  const DomeAndFold d = dome_and_fold();
  auto& reg = registry();
  const auto& robot_plugin = reg.load("baxter");
  const std::shared_ptr<Robot> robot = robot_plugin.create_robot();
  robot->configure(ParamValues::defaults(robot_plugin.info.params));
  const auto& G = robot->gripper();
  const double jaw_reach = G.open_gap_m / 2 + G.finger_thickness_m;
  EXPECT_NEAR(jaw_reach, 0.045, 1e-12) << "the Baxter's fingers: 7 cm open, 1 cm thick";
  auto plan = [&](const GraspPose& g, const std::map<std::string, ParamValue>& set) {
    const auto& plugin = reg.load("grasp_waypoints");
    auto stage = plugin.create_stage();
    Hardware hw;
    hw.robot = robot.get();
    stage->connect(hw);
    ParamValues p = ParamValues::defaults(plugin.info.params);
    for (const auto& [k, v] : set) p.set(k, v);
    stage->configure(p);
    Frame frame;
    frame.put("cloud", d.view);
    frame.put("grasp", g);
    StageBinding b;
    b.stage_id = "execute";
    b.plugin = "grasp_waypoints";
    b.inputs = {{"grasp", {"grasp", PortType::grasp}},
                {"ranked", {"", PortType::pose_list}},
                {"drum", {"", PortType::transform}},
                {"camera_pose", {"", PortType::transform}},
                {"cloud", {"cloud", PortType::cloud}}};
    b.outputs = {{"grasp", {"execute.grasp", PortType::grasp}},
                 {"trajectory", {"execute.trajectory", PortType::joint_trajectory}},
                 {"tip_path", {"execute.tip_path", PortType::pose_list}},
                 {"execution", {"execute.execution", PortType::report}}};
    StageContext ctx(frame, b, "");
    stage->process(ctx);
    return frame.get<Report>("execute.execution");
  };
  const GraspPose &fold = d.poses.poses[1], &hole = d.poses.poses[2], &dome = d.poses.poses[3];
  const std::map<std::string, ParamValue> landing{{"landing_press_force", 10.0}};
  const Report on_dome = plan(dome, landing), on_fold = plan(fold, landing), at_hole = plan(hole, landing), off = plan(dome, {});
  ASSERT_NE(on_dome.number("tip_drop_m"), nullptr);
  EXPECT_GT(*on_dome.number("tip_drop_m"), 0.001);
  EXPECT_LT(*on_dome.number("tip_drop_m"), 0.004);
  EXPECT_EQ(*on_dome.number("fingers_land"), 1);
  EXPECT_EQ(*on_dome.number("press_force_N"), 10.0);
  ASSERT_NE(on_fold.number("tip_drop_m"), nullptr);
  EXPECT_NEAR(*on_fold.number("tip_drop_m"), 0.0205, 0.001) << "the fold's near finger over the dome's flank, 3.45 cm high";
  EXPECT_EQ(*on_fold.number("fingers_land"), 0);
  EXPECT_EQ(*on_fold.number("press_force_N"), 2.0) << "fingers that drop freely keep the light press";
  EXPECT_EQ(at_hole.number("tip_drop_m"), nullptr) << "the footprints are not seen";
  EXPECT_EQ(*at_hole.number("fingers_land"), 1);
  EXPECT_EQ(*at_hole.number("press_force_N"), 10.0);
  EXPECT_EQ(*off.number("press_force_N"), 2.0) << "off by default";
  EXPECT_EQ(off.number("fingers_land"), nullptr);
  // The same number as the selector's finger check and the core's function.
  EXPECT_DOUBLE_EQ(*on_fold.number("tip_drop_m"), fingertip_drop_m(d.view, fold, jaw_reach, G.finger_thickness_m, G.pad_width_m));
  // Asked for more than the fold gives, its fingers land too.
  EXPECT_EQ(*plan(fold, {{"landing_press_force", 10.0}, {"landing_drop", 0.03}}).number("press_force_N"), 10.0);
}

// Known answers on hand-made candidates, the camera 1 m above the world's origin looking down:
// a spot to avoid (world) 2 cm from the highest candidate's target puts it after the others,
// each group by height; at avoid_within 1 cm it is not that spot; a spot that the candidates
// were shifted 5 cm away from changes nothing. Spots need the camera's pose: a frame without one
// is refused, and a list that is not x y z triples is refused at configure.
TEST(BinPicking, SpotsToAvoidRankLastAmongTheCandidatesClearOfTheWalls) {
  GraspPose high, mid, low;
  high.height_above_floor_m = 0.08, high.position = {0.10, 0.0, 0.92};
  mid.height_above_floor_m = 0.06, mid.position = {-0.10, 0.0, 0.94};
  low.height_above_floor_m = 0.03, low.position = {0.0, 0.10, 0.97};
  PoseList poses;
  poses.poses = {low, high, mid};
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();  // camera z down onto the floor
  X_WS.translation() = Eigen::Vector3d(0, 0, 1.0);
  X_WS.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const auto& plugin = registry().load("highest_above_floor");
  auto ranked_heights = [&](const std::map<std::string, ParamValue>& set, bool with_pose = true) {
    return highest_above_floor_ranks(poses, set, with_pose ? std::optional<Eigen::Isometry3d>(X_WS) : std::nullopt);
  };
  const Eigen::Vector3d high_W = X_WS * high.position;
  const Eigen::Vector3d near_high = high_W + Eigen::Vector3d(0.0, 0.02, 0.0);
  const std::vector<double> spot{near_high.x(), near_high.y(), near_high.z()};
  EXPECT_NEAR(high_W.x(), 0.10, 1e-9);
  EXPECT_NEAR(high_W.z(), 0.08, 1e-9) << "the camera looks down: the target lies 8 cm above the floor";
  EXPECT_EQ(ranked_heights({{"avoid_points", spot}}), (std::vector<double>{0.06, 0.03, 0.08}));
  EXPECT_EQ(ranked_heights({{"avoid_points", spot}, {"avoid_within", 0.01}}), (std::vector<double>{0.08, 0.06, 0.03}));
  const std::vector<double> far{high_W.x() + 0.05, high_W.y(), high_W.z()};
  EXPECT_EQ(ranked_heights({{"avoid_points", far}}), (std::vector<double>{0.08, 0.06, 0.03}));
  EXPECT_EQ(ranked_heights({}), (std::vector<double>{0.08, 0.06, 0.03})) << "none by default";
  try {
    ranked_heights({{"avoid_points", spot}}, false);
    ADD_FAILURE() << "spots in the world with no camera pose must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("does not say where its camera was"), std::string::npos) << e.what();
  }
  auto stage = plugin.create_stage();
  ParamValues p = ParamValues::defaults(plugin.info.params);
  p.set("avoid_points", std::vector<double>{0.1, 0.2});
  try {
    stage->configure(p);
    ADD_FAILURE() << "two numbers are not a spot";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not x y z triples"), std::string::npos) << e.what();
  }
}

// Known answer: two high ridges off-centre and a lower one through the middle of the cloth. The
// paper's rule takes the highest; `nearest_to_cloth_centroid` the one through the middle, keeping
// the wrinkle frame (sliding axis along the crest). With max_distance under the gap to every
// candidate, the frame ends nothing_to_grasp and the centroid fallback grasps.
TEST(BinPicking, ClothCentroidSelectorTakesTheRidgeThroughTheMiddle) {
  auto p = ridge_scene(0.0);
  p.cloth_half_extent = {0.20, 0.15};
  // Symmetric, so the cloth region's centroid lies on the middle crest: high ridges either side.
  p.ridges = {{Eigen::Vector2d(0.15, 0.0), M_PI / 2, 0.16, 0.05, 0.012},
              {Eigen::Vector2d(0.0, 0.0), M_PI / 2, 0.16, 0.03, 0.012},
              {Eigen::Vector2d(-0.15, 0.0), M_PI / 2, 0.16, 0.05, 0.012}};
  p.random_ridges = 0;
  const auto s = synthetic::render(p);
  const fs::path dir = fs::temp_directory_path() / ("crease_cloth_centroid_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto descriptor = [&](const std::string& name, const std::string& select_params) {
    const fs::path f = dir / (name + ".yaml");
    std::ofstream(f) << "crease: 1\nname: " << name << "\nsource:\n  plugin: synthetic_bin\nstages:\n"
                     << "  - id: segment\n    plugin: bin\n"
                     << "  - include: " << pipeline("common/cues.yaml") << "\n    params:\n      entropy: {threshold: 0.65}\n"
                     << "  - include: " << pipeline("common/wrinkle_grasps.yaml") << "\n"
                     << "  - id: select\n    plugin: nearest_to_cloth_centroid\n    params: {" << select_params << "}\n"
                     << "  - id: fallback\n    plugin: centroid\n    fallback_for: select\n";
    return f.string();
  };
  auto on_middle = [&](const Outcome& o) {
    const auto& g = o.frame.get<GraspPose>("select.grasp");
    const Plane& pl = o.frame.get<Plane>("segment.plane");
    const double to_high =
        std::min(distance_to_segment(g.position, s.crest_segments_camera[0].first, s.crest_segments_camera[0].second, pl),
                 distance_to_segment(g.position, s.crest_segments_camera[2].first, s.crest_segments_camera[2].second, pl));
    const double to_middle = distance_to_segment(g.position, s.crest_segments_camera[1].first, s.crest_segments_camera[1].second, pl);
    return to_middle < to_high;
  };
  const auto paper = run_on(s.cloud, "baselines/paper_as_published.yaml");
  ASSERT_EQ(paper.frame.status, "ok") << paper.frame.reason;
  EXPECT_FALSE(on_middle(paper)) << "the paper's rule takes the highest ridge";

  const auto middle = run_on(s.cloud, descriptor("middle", "max_distance: 0.08"));
  ASSERT_EQ(middle.frame.status, "ok") << middle.frame.reason;
  EXPECT_TRUE(middle.frame.fallback_stage.empty()) << "a wrinkle frame lies near the middle; no fallback";
  EXPECT_TRUE(on_middle(middle));
  // The wrinkle frame: the jaws slide along the crest (the cloth's y), within 20 deg.
  const auto& g = middle.frame.get<GraspPose>("select.grasp");
  const Eigen::Vector3d crest = (s.crest_segments_camera[1].second - s.crest_segments_camera[1].first).normalized();
  EXPECT_GT(std::abs(g.sliding_axis().dot(crest)), std::cos(20.0 * M_PI / 180.0));
  // Ranked nearest first.
  const auto& ranked = middle.frame.get<PoseList>("select.ranked").poses;
  for (std::size_t k = 1; k < ranked.size(); ++k) EXPECT_GE(ranked[k - 1].score, ranked[k].score);

  const auto none_near = run_on(s.cloud, descriptor("none_near", "max_distance: 0.005"));
  ASSERT_EQ(none_near.frame.status, "ok") << none_near.frame.reason;
  EXPECT_EQ(none_near.frame.fallback_stage, "fallback") << "no frame within 5 mm of the centroid: the centroid baseline grasps";
  fs::remove_all(dir);
}

// crease's moment images follow PCL's IntegralImageNormalEstimation (COVARIANCE_MATRIX): PCL is
// the reference. Same defined pixels; normals within 2 deg and curvature within 10% of PCL's
// (relative) or 2e-4 (absolute), in 99% of them. PCL forms the covariance in float from raw sums,
// crease in double about a reference point, so they differ a little where curvature is tiny.
TEST(Surface, MomentImagesMatchPclIntegralImageNormals) {
  auto p = ridge_scene(0.3);
  p.random_ridges = 4;
  const Cloud c = synthetic::render(p).cloud;
  for (int window : {7, 13, 21}) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr pc(new pcl::PointCloud<pcl::PointXYZ>);
    pc->width = c.width;
    pc->height = c.height;
    pc->is_dense = false;
    pc->points.resize(c.size());
    for (std::size_t i = 0; i < c.size(); ++i) pc->points[i].getVector3fMap() = c.points[i];
    pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
    ne.setMaxDepthChangeFactor(0.02f);
    ne.setNormalSmoothingSize(static_cast<float>(window));
    ne.setDepthDependentSmoothing(false);
    ne.setInputCloud(pc);
    pcl::PointCloud<pcl::Normal> ref;
    ne.compute(ref);
    const auto e = surface::integral_image(c, window, 0.02f);
    int both = 0, only_one = 0, normal_ok = 0, curvature_ok = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      const bool a = std::isfinite(ref.points[i].normal_x) && c.valid(i), b = std::isfinite(e.normals[i].x());
      if (a != b) { ++only_one; continue; }
      if (!a) continue;
      ++both;
      Eigen::Vector3f n(ref.points[i].normal_x, ref.points[i].normal_y, ref.points[i].normal_z);
      normal_ok += std::abs(n.normalized().dot(e.normals[i])) > std::cos(2.0 * M_PI / 180.0);
      const float rc = ref.points[i].curvature, cc = e.curvature[i];
      curvature_ok += std::abs(rc - cc) <= std::max(2e-4f, 0.1f * rc);
    }
    ASSERT_GT(both, 10000) << "window " << window;
    EXPECT_LE(only_one, both / 1000) << "window " << window << ": pixels defined by one estimate only";
    EXPECT_GE(normal_ok, 0.99 * both) << "window " << window;
    EXPECT_GE(curvature_ok, 0.99 * both) << "window " << window;
  }
}

// One moment image serves every window: estimating twice from it equals two one-shot estimates,
// and a mask leaves the pixels outside it undefined without changing those inside.
TEST(Surface, SharedMomentsGiveTheSameEstimates) {
  const Cloud c = synthetic::render(ridge_scene(0.1)).cloud;
  SurfaceMoments m;
  surface::compute_moments(c, 0.02f, m);
  std::vector<std::uint8_t> mask(c.size(), 0);
  for (std::size_t i = 0; i < c.size(); i += 2) mask[i] = 1;
  for (int window : {9, 17}) {
    const auto one_shot = surface::integral_image(c, window, 0.02f);
    std::vector<Eigen::Vector3f> n;
    std::vector<float> k;
    surface::estimate(c, m, window, &n, &k, &mask);
    int compared = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!mask[i]) {
        EXPECT_FALSE(std::isfinite(n[i].x()));
        continue;
      }
      EXPECT_EQ(std::isfinite(n[i].x()), std::isfinite(one_shot.normals[i].x()));
      if (!std::isfinite(n[i].x())) continue;
      ++compared;
      EXPECT_FLOAT_EQ(n[i].dot(one_shot.normals[i]), 1.0f);
      EXPECT_FLOAT_EQ(k[i], one_shot.curvature[i]);
    }
    EXPECT_GT(compared, 5000);
  }
}

// `fallback_for` is checked at load: it names an earlier stage, and the fallback's outputs are
// ports of that stage with the same types.
TEST(Descriptors, FallbackForIsCheckedAtLoad) {
  auto try_load = [](const std::string& stages) -> std::string {
    fs::path f = fs::temp_directory_path() / ("crease_fallback_" + std::to_string(::getpid()) + ".yaml");
    std::ofstream(f) << "crease: 1\nname: t\ndescription: t\nsource:\n  plugin: synthetic_bin\nstages:\n"
                        "  - id: segment\n    plugin: bin\n" << stages;
    try {
      load_pipeline(f.string(), registry());
    } catch (const ConfigError& e) {
      fs::remove(f);
      return e.what();
    }
    fs::remove(f);
    return "";
  };
  const std::string unknown = try_load("  - id: fb\n    plugin: centroid\n    fallback_for: select\n");
  EXPECT_NE(unknown.find("fallback_for"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("earlier stages: segment"), std::string::npos) << unknown;
  const std::string mismatch = try_load("  - id: fb\n    plugin: centroid\n    fallback_for: segment\n");
  EXPECT_NE(mismatch.find("has no port of that name and type on 'segment'"), std::string::npos) << mismatch;
  EXPECT_EQ(try_load("  - id: select\n    plugin: highest_point\n  - id: fb\n    plugin: centroid\n    fallback_for: select\n"), "");
}

// On a 640x480 view, normals from the lattice (cells of 3 x 3 pixels whose moments are summed,
// a window per cell, the rest filled in) agree with those from every pixel's own window where
// both average the same pixels.
TEST(Surface, LatticeNormalsAgreeWithFullResolutionOnes) {
  auto p = ridge_scene(0.3);
  p.random_ridges = 4;
  const double sx = 640.0 / p.width, sy = 480.0 / p.height;
  p.fx *= sx, p.cx *= sx, p.fy *= sy, p.cy *= sy;
  p.width = 640, p.height = 480;
  const Cloud c = synthetic::render(p).cloud;
  // 33 px: 11 cells of 3, so that both estimates average the same pixels around each cell centre.
  const int window = 33;
  EXPECT_EQ(organized::resolution_lattice(organized::focal_px(c)), 3);
  SurfaceMoments full, coarse;
  surface::compute_moments(c, 0.02f, full, 1);
  surface::compute_moments(c, 0.02f, coarse, 3);
  std::vector<Eigen::Vector3f> a, b;
  std::vector<float> ka, kb;
  surface::estimate(c, full, window, &a, &ka);
  surface::estimate(c, coarse, window, &b, &kb);
  int both = 0, close = 0, only_full = 0, full_defined = 0, on_n = 0, off_n = 0, on_close = 0, off_close = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const bool fa = std::isfinite(a[i].x()), fb = std::isfinite(b[i].x());
    only_full += fa && !fb;
    full_defined += fa;
    // Where the full-resolution window shrank at a depth change or an invalid pixel, the two
    // average different pixels (a cell with one invalid pixel still has a depth); compare the rest.
    if (!fa || !fb || full.edge_distance[i] < window) continue;
    ++both;
    close += a[i].dot(b[i]) > std::cos(5.0 * M_PI / 180.0);
    const bool on = (i / c.width) % 3 == 1 && (i % c.width) % 3 == 1;
    (on ? on_n : off_n)++;
    (on ? on_close : off_close) += a[i].dot(b[i]) > std::cos(5.0 * M_PI / 180.0);
  }
  std::cout << "within 5 deg: cell centres " << on_close << "/" << on_n << ", filled in " << off_close << "/" << off_n << "\n";
  ASSERT_GT(both, 100000);
  EXPECT_LT(only_full, full_defined / 20) << "the lattice leaves few pixels undefined that every pixel defines";
  EXPECT_GE(close, 0.99 * both) << "normals within 5 deg where both average the same pixels";
}

// The rim cut by the view's edge, and seen at a steep angle: the camera moved and tilted so that
// one wall leaves the image. With the bin's size known, the unseen side is placed from the
// opposite one and the rectangle has the bin's size; the report says which sides were seen.
TEST(BinSegmenter, RimCutByTheViewEdgeIsCompletedFromTheKnownSize) {
  const fs::path d = fs::temp_directory_path() / ("crease_rim_prior_" + std::to_string(::getpid()));
  fs::create_directories(d);
  // The synthetic bin: 0.42 x 0.32 m inside, 1.5 cm walls -> 0.45 x 0.35 m over the rim.
  std::ofstream(d / "bin.yaml") << "crease: 1\nname: t\ndescription: t\nsource:\n  plugin: synthetic_bin\nstages:\n"
                                   "  - id: segment\n    plugin: bin\n    params: {bin_length: 0.45, bin_width: 0.35}\n";
  int cut = 0;
  for (double offset : {0.12, 0.15}) {
    auto p = ridge_scene(0.1);
    p.camera_offset = {offset, 0.0};
    p.camera_tilt_rad = 0.25;
    auto o = run_on(synthetic::render(p).cloud, (d / "bin.yaml").string());
    ASSERT_TRUE(o.frame.has("segment.bin")) << o.frame.reason;
    const auto& r = o.frame.get<Report>("segment.bin");
    ASSERT_NE(o.frame.status, "no_bin") << "offset " << offset << ": " << o.frame.reason;
    cut += *r.number("sides_from_prior") >= 1;
    std::cout << "offset " << offset << ": rim seen " << *r.number("rim_seen") << ", sides seen " << *r.number("sides_seen") << ", from the size " << *r.number("sides_from_prior") << ", " << *r.number("bin_length_m") << " x " << *r.number("bin_width_m") << " m\n";
    EXPECT_LT(*r.number("rim_seen"), 0.95) << "offset " << offset << ": part of the rim is out of view";
    EXPECT_NEAR(*r.number("bin_length_m"), 0.45, 0.03) << "offset " << offset;
    EXPECT_NEAR(*r.number("bin_width_m"), 0.35, 0.03) << "offset " << offset;
  }
  EXPECT_GE(cut, 1) << "at least one view needs the known size to place a side";
  fs::remove_all(d);
}

// One flat cloth with no wrinkle (6 mm thick, below min_cloth_height): the segmenter sees a
// thin cloth instead of an empty bin, the wrinkle stages find nothing, and the fallback selector
// (centroid) grasps it on the cloth; the result says so.
TEST(BinPicking, FlatThinClothIsGraspedNotCalledEmpty) {
  auto p = ridge_scene(0.5);
  p.ridges.clear();
  p.random_ridges = 0;
  const auto scene = synthetic::render(p);
  auto o = run_on(scene.cloud);
  EXPECT_EQ(o.frame.status, "ok") << o.frame.reason;
  const auto& bin = o.frame.get<Report>("segment.bin");
  EXPECT_EQ(*bin.number("thin_cloth"), 1.0);
  EXPECT_EQ(o.frame.fallback_stage, "fallback");
  EXPECT_FALSE(o.frame.fallback_after.empty());
  ASSERT_TRUE(o.frame.has("select.grasp"));
  const auto& g = o.frame.get<GraspPose>("select.grasp");
  const double h = o.frame.get<Plane>("segment.plane").signed_distance(g.position);
  EXPECT_GT(h, 0.002) << "the target lies on the cloth, above the floor";
  EXPECT_LT(h, 0.015);
}

// The same bin, empty: no thin cloth either, and no fallback runs after the segmenter's verdict.
TEST(BinSegmenter, EmptyBinStaysEmptyWithTheThinClothSearch) {
  auto p = ridge_scene(0.2);
  p.with_cloth = false;
  auto o = run_on(synthetic::render(p).cloud);
  EXPECT_EQ(o.frame.status, "nothing_to_grasp") << o.frame.reason;
  EXPECT_EQ(o.frame.ended_by, "segment");
  EXPECT_TRUE(o.frame.fallback_stage.empty());
  EXPECT_EQ(*o.frame.get<Report>("segment.bin").number("thin_cloth"), 0.0);
}

// Failure 1 of the issue: cloth lying over the rim makes a blob at rim height. Simulated scenes
// (crease sim --scene bin_over_rim) with the last cloth draped over a wall, and the known bin
// size placing nothing: the bin must be found, the rim reported mostly seen, the grasp on cloth.
// Failure 2: one thin cloth spread flat (--scene bin_flat): a grasp on the cloth, never "empty".
// Seeds 31-32 and 41-42 are used by no other test or benchmark.
TEST(BinPicking, ClothOverTheRimAndAThinFlatClothGiveAGraspOnTheCloth) {
  struct Case { std::string scene, cloths; int seed; };
  for (const auto& k : {Case{"bin_over_rim", "small_towel,towel", 31}, Case{"bin_over_rim", "towel,shirt", 32},
                        Case{"bin_flat", "towel", 41}, Case{"bin_flat", "small_towel", 42},
                        // A tall crumpled pile whose edges out-vote the rim's (was no_bin, "a blob").
                        Case{"bin", "shirt,towel", 9007}}) {
    LoadOptions lo;
    lo.source_params = {{"scene", k.scene}, {"cloth", k.cloths}, {"seed", std::to_string(k.seed)}};
    Pipeline p(load_pipeline(pipeline("sim/bin_picking.yaml"), registry(), lo));
    Frame f;
    ASSERT_TRUE(p.next(f));
    p.process(f, "");
    const std::string what = k.scene + " " + k.cloths + " seed " + std::to_string(k.seed);
    ASSERT_EQ(f.status, "ok") << what << ": " << f.reason;
    const auto& bin = f.get<Report>("segment.bin");
    EXPECT_GE(*bin.number("rim_seen"), 0.5) << what;
    EXPECT_GE(*bin.number("sides_seen"), 3) << what;
    const auto& judged = f.get<Report>("judge.outcome");
    EXPECT_EQ(*judged.number("target_on_cloth"), 1.0) << what << ": target " << *judged.number("target_to_cloth_m") << " m from the cloth";
    if (k.scene == "bin_flat") EXPECT_EQ(*bin.number("thin_cloth"), 1.0) << what;
    if (k.seed == 9007) EXPECT_EQ(*bin.number("rim_height_not_best_voted"), 1.0) << what;
  }
}

// The realism statistic, checked on surfaces whose answer is known before it is reported on
// real and simulated piles: a plane tilted 30 deg (tilt 30, no relief), a flat plane (tilt 0),
// and a corrugation z = A sin(2 pi x / L), A = 1 cm, L = 8 cm (slopes up to 38 deg, median ~25,
// relief of several mm).
TEST(SurfaceStatistics, KnownSurfacesGiveTheirTiltAndRelief) {
  auto render = [](auto depth_at) {
    Cloud c;
    c.width = 224;
    c.height = 171;
    const double fx = 213.0, fy = 213.0, cx = 112.0, cy = 85.5;
    for (std::uint32_t v = 0; v < c.height; ++v)
      for (std::uint32_t u = 0; u < c.width; ++u) {
        const Eigen::Vector3d d((u - cx) / fx, (v - cy) / fy, 1.0);
        double t = 0.9;  // fixed-point iteration for z(x, y) surfaces: converges for gentle slopes
        for (int k = 0; k < 50; ++k) t = depth_at(t * d.x(), t * d.y());
        c.points.push_back((t * d).cast<float>());
      }
    c.origin = "synthetic surface";
    return c;
  };
  auto stats = [&](const Cloud& c) {
    auto o = run_on(c, "bench/surface_known.yaml");
    EXPECT_EQ(o.frame.status, "ok") << o.frame.reason;
    const auto r = o.frame.get<Report>("surface.surface");
    for (const auto& [k, x] : r.numbers) std::printf("%s %.4f  ", k.c_str(), x);
    std::printf("\n");
    return r;
  };
  auto number = [](const Report& r, const std::string& k) {
    const double* x = r.number(k);
    EXPECT_NE(x, nullptr) << k;
    return x ? *x : std::nan("");
  };
  const double tilt = 30.0 * M_PI / 180;
  const auto tilted = stats(render([&](double x, double) { return 0.9 - 0.5 * std::tan(tilt) * x * 0.2; }));
  const double expected = std::atan(0.5 * std::tan(tilt) * 0.2) * 180 / M_PI;
  EXPECT_NEAR(number(tilted, "tilt_p50_deg"), expected, 1.0);
  EXPECT_LT(number(tilted, "relief_p75_m"), 0.0005);
  const auto steep = stats(render([&](double x, double) { return 0.9 - std::tan(tilt) * x; }));
  EXPECT_NEAR(number(steep, "tilt_p50_deg"), 30.0, 1.5);
  EXPECT_NEAR(number(steep, "tilt_p90_deg"), 30.0, 1.5);
  const auto flat = stats(render([](double, double) { return 0.9; }));
  EXPECT_LT(number(flat, "tilt_p90_deg"), 1.0);
  EXPECT_LT(number(flat, "relief_p90_m"), 0.0005);
  EXPECT_NEAR(number(flat, "height_p50_m"), 0.1, 0.001);
  const auto wavy = stats(render([](double x, double) { return 0.9 + 0.01 * std::sin(2 * M_PI * x / 0.08); }));
  EXPECT_GT(number(wavy, "tilt_p50_deg"), 20.0);
  EXPECT_LT(number(wavy, "tilt_p50_deg"), 40.0);
  EXPECT_GT(number(wavy, "relief_p75_m"), 0.003);
  EXPECT_LT(number(wavy, "relief_p90_m"), 0.0105);
}

namespace {
std::string data_dir() {
  if (const char* d = std::getenv("CREASE_DATA")) return std::string(d) + "/picoflexx/bin";
  for (const char* rel : {"/../shared/data/picoflexx/bin", "/../../shared/data/picoflexx/bin"}) {
    fs::path p = fs::path(CREASE_SOURCE_DIR).string() + rel;
    if (fs::is_directory(p)) return p.string();
  }
  return "";
}
}  // namespace

TEST(RealRecordings, BinPickingOnEveryRecording) {
  std::string dir = data_dir();
  if (dir.empty()) GTEST_SKIP() << "real PicoFlexx recordings not found (set CREASE_DATA or put shared/ beside the repository)";
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".pcd") continue;
    ++files;
    Cloud c = io::read_cloud(e.path().string());
    auto o = run_on(c);
    const std::string name = e.path().stem().string();
    ASSERT_NE(o.frame.status, "no_bin") << name << ": " << o.frame.reason;
    if (o.frame.status != "ok") {
      EXPECT_EQ(o.frame.status, "nothing_to_grasp") << name;
      EXPECT_EQ(name, "bin_5") << "only bin_5 is empty: " << o.frame.reason;
      continue;
    }
    EXPECT_NE(name, "bin_5") << "the empty bin gave a grasp";
    const auto& g = o.frame.get<GraspPose>("select.grasp");
    const Plane& pl = o.frame.get<Plane>("segment.plane");
    EXPECT_GE(pl.signed_distance(g.position), 0.01) << name << ": target not on cloth";
    // Inside the bin: within the rim contour (in the plane).
    const auto& v = o.frame.get<Polygon>("segment.contour").vertices;
    Eigen::Vector3d q = pl.project(g.position);
    int sign = 0;
    bool inside = true;
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector3d a = pl.project(v[k]), b = pl.project(v[(k + 1) % 4]);
      double s = (b - a).cross(q - a).dot(pl.normal);
      int sg = s > 0 ? 1 : -1;
      if (sign == 0) sign = sg;
      inside &= sg == sign;
    }
    EXPECT_TRUE(inside) << name << ": target outside the bin contour";
    EXPECT_NEAR((g.rotation.transpose() * g.rotation - Eigen::Matrix3d::Identity()).norm(), 0, 1e-9) << name;
    EXPECT_NEAR(g.rotation.determinant(), 1.0, 1e-9) << name;
  }
  EXPECT_EQ(files, 7);
}

// The recovery task's perception on the real hanging cloth (no machine model exists for it): the
// strip cropped by the box of pipelines/hanging_strip.yaml, then the shared cue, path and frame
// stages. Every candidate and the grasp must lie on the strip, sliding along it within 20 deg.
TEST(RealRecordings, HangingStripGraspLiesOnItAlongIt) {
  std::string dir = data_dir();
  const fs::path file = fs::path(dir).parent_path() / "drum" / "hanging_1.pcd";
  if (dir.empty() || !fs::exists(file)) GTEST_SKIP() << "the real recording drum/hanging_1.pcd was not found (set CREASE_DATA or put shared/ beside the repository)";
  const Cloud c = io::read_cloud(file.string());
  auto o = run_on(c, "hanging_strip.yaml");
  ASSERT_EQ(o.frame.status, "ok") << o.frame.reason;
  // The strip: its points in the box, and their principal direction on the reference plane
  // (the frames are projected on it, so that is the direction the sliding axis can take).
  const auto& inside = o.frame.get<PointMask>("segment.inside").values;
  const Plane& pl = o.frame.get<Plane>("segment.plane");
  std::vector<Eigen::Vector3d> strip;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < c.size(); ++i)
    if (inside[i]) strip.push_back(c.points[i].cast<double>()), mean += strip.back();
  ASSERT_GT(strip.size(), 2000u);
  mean /= static_cast<double>(strip.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : strip) {
    const Eigen::Vector3d d = pl.project(p) - pl.project(mean);
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d along = es.eigenvectors().col(2);
  EXPECT_GT(std::abs(along.y()), 0.95) << "the strip hangs down the image";
  auto on_strip = [&](const Eigen::Vector3d& g) {
    double best = 1e9;
    for (const auto& p : strip) best = std::min(best, (p - g).norm());
    return best;
  };
  const auto& g = o.frame.get<GraspPose>("select.grasp");
  EXPECT_LT(on_strip(g.position), 0.01) << "grasp off the strip";
  EXPECT_LT(std::acos(std::min(1.0, std::abs(g.sliding_axis().dot(along)))) * 180 / M_PI, 20.0) << "sliding axis across the strip";
  const auto& poses = o.frame.get<PoseList>("poses.poses").poses;
  ASSERT_FALSE(poses.empty());
  int along_count = 0;
  for (const auto& p : poses) {
    EXPECT_LT(on_strip(p.position), 0.015);
    along_count += std::acos(std::min(1.0, std::abs(p.sliding_axis().dot(along)))) * 180 / M_PI < 20.0;
  }
  std::cout << poses.size() << " candidates on the strip, " << along_count << " sliding along it within 20 deg; grasp sliding axis "
            << std::acos(std::min(1.0, std::abs(g.sliding_axis().dot(along)))) * 180 / M_PI << " deg off the strip\n";
}

// The two task descriptors share every stage after segmentation: same ids, same plugins, in the
// same order; only the segmenter and the selector differ (and the fallback selectors, which stand
// in for the selectors on a cloth with no wrinkle path: centroid in the bin, the misplaced point
// nearest the camera at the door).
TEST(Descriptors, RecoveryAndBinPickingShareEveryStageAfterSegmentation) {
  const auto bin = load_pipeline(pipeline("bin_picking.yaml"), registry());
  const auto wm = load_pipeline(pipeline("wm_recovery.yaml"), registry());
  // Each has one fallback selector, standing in for its selector on a cloth with no wrinkle path.
  for (const auto* s : {&bin, &wm}) {
    int fallbacks = 0;
    for (const auto& st : s->stages) fallbacks += st.fallback_for == "select";
    EXPECT_EQ(fallbacks, 1) << s->name;
  }
  auto plugins = [](const PipelineSpec& s) {
    std::vector<std::pair<std::string, std::string>> v;
    for (const auto& st : s.stages)
      if (st.fallback_for.empty()) v.emplace_back(st.id, st.plugin);
    return v;
  };
  const auto a = plugins(bin), b = plugins(wm);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GE(a.size(), 4u);
  EXPECT_EQ(a.front().first, "segment");
  EXPECT_EQ(a.front().second, "bin");
  EXPECT_EQ(b.front().second, "drum_registration");
  EXPECT_EQ(a.back().second, "highest_above_floor");
  EXPECT_EQ(b.back().second, "farthest_from_drum_centre");
  for (std::size_t k = 1; k + 1 < a.size(); ++k) EXPECT_EQ(a[k], b[k]) << "stage " << k;
  // Also the simulated, judged pair.
  const auto sa = plugins(load_pipeline(pipeline("sim/bin_picking.yaml"), registry()));
  const auto sb = plugins(load_pipeline(pipeline("sim/wm_recovery.yaml"), registry()));
  ASSERT_EQ(sa.size(), sb.size());
  for (std::size_t k = 1; k + 2 < sa.size(); ++k) EXPECT_EQ(sa[k], sb[k]) << "stage " << k;
}

TEST(Reference, GeneratedDocsAreUpToDate) {
  // The reference lists every plugin of a full build, the ROS 1 ones included.
  if (!registry().has("rosbag")) GTEST_SKIP() << "built without ROS 1: docs/reference/plugins.md lists its plugins too";
  std::vector<PluginInfo> infos;
  for (const auto& n : registry().names()) infos.push_back(registry().load(n).info);
  fs::path doc = fs::path(CREASE_SOURCE_DIR) / "docs/reference/plugins.md";
  ASSERT_TRUE(fs::exists(doc)) << doc;
  std::ifstream f(doc);
  std::string committed((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_EQ(committed, reference_markdown(infos)) << "docs/reference/plugins.md is stale: run `build/bin/crease docs`";
}
