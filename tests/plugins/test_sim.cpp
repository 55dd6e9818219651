// The simulated world: scene ids, generation (cloth stays in the bin / hangs over the lip),
// layers do not pass through each other, determinism, dataset round trip, and the grasp judge's
// validation on scripted grasps (across a crest > along it; flat, one-node and empty grasps fail).
#include <crease/error.hpp>
#include <crease/picoflexx/simulated.hpp>
#include <crease/sim/judge.hpp>
#include <crease/sim/scene.hpp>
#include <crease/sim/scripted.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <cstring>
#include <filesystem>

using namespace crease;
using namespace crease::sim;

namespace {
SceneSpec one_cloth(SceneKind kind, std::uint64_t seed, const std::string& cloth) {
  SceneSpec s;
  s.kind = kind;
  s.cloths = {cloth};
  s.seed = seed;
  return s;
}
SceneSpec bin_spec(std::uint64_t seed, const std::string& cloth = "small_towel") { return one_cloth(SceneKind::bin, seed, cloth); }
SceneSpec drum_spec(std::uint64_t seed, const std::string& cloth = "small_towel") { return one_cloth(SceneKind::drum, seed, cloth); }

double height(const Truth& t, const Eigen::Vector3d& p) { return t.reference_plane.signed_distance(p); }

// A grasp straight down at `p`, fingers closing across `sliding`.
GraspPose down_at(const Eigen::Vector3d& p, const Eigen::Vector3d& sliding) {
  return GraspPose::from_axes(p, -Eigen::Vector3d::UnitZ(), sliding);
}

int trials() {
  const char* e = std::getenv("CREASE_JUDGE_TRIALS");
  return e ? std::max(1, std::atoi(e)) : 4;
}
}  // namespace

TEST(SimScene, IdsRoundTripAndBadIdsAreRefused) {
  SceneSpec s = bin_spec(42, "towel");
  s.cloths.push_back("jeans");
  s.stiffness = "stiff";
  const SceneSpec r = SceneSpec::parse(s.id());
  EXPECT_EQ(r.id(), s.id());
  EXPECT_EQ(r.cloths.size(), 2u);
  EXPECT_THROW(SceneSpec::parse("bin:towel:7"), Error);
  EXPECT_THROW(SceneSpec::parse("sim:bin:sock:default:7"), Error);
  EXPECT_THROW(SceneSpec::parse("sim:bin:towel:default:seven"), Error);
  try {
    cloth_kind("sock");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("small_towel"), std::string::npos);
  }
}

TEST(SimScene, ClothSettlesInsideTheBinInLayersThatDoNotInterpenetrate) {
  auto world = World::generate(bin_spec(3, "towel"));
  const Truth& t = world->truth();
  ASSERT_TRUE(t.bin);
  ASSERT_EQ(t.cloth_nodes.size(), 1u);
  EXPECT_EQ(t.cloth_nodes[0].size(), 51u * 31u) << "10 mm nodes";
  const Eigen::Isometry3d X_BW = t.bin->X_WB.inverse();
  int outside = 0;
  double top = 0;
  for (const auto& p : t.cloth_nodes[0]) {
    const Eigen::Vector3d q = X_BW * p;
    outside += std::abs(q.x()) > t.bin->inner_length_m / 2 + 0.005 || std::abs(q.y()) > t.bin->inner_width_m / 2 + 0.005;
    top = std::max(top, height(t, p));
  }
  EXPECT_LE(outside, static_cast<int>(t.cloth_nodes[0].size() / 100));
  EXPECT_GT(top, 0.02) << "a crumpled pile, not a flat sheet";
  // Thickness constraint: no two non-neighbouring nodes closer than half the contact distance.
  const auto& n = t.cloth_nodes[0];
  int close = 0;
  for (std::size_t i = 0; i < n.size(); ++i)
    for (std::size_t j = i + 1; j < n.size(); ++j) {
      const int ri = static_cast<int>(i) / 51, ci = static_cast<int>(i) % 51, rj = static_cast<int>(j) / 51, cj = static_cast<int>(j) % 51;
      if (std::abs(ri - rj) <= 1 && std::abs(ci - cj) <= 1) continue;
      close += (n[i] - n[j]).norm() < 0.004;
    }
  EXPECT_LE(close, 5) << "cloth layers pass through each other";
}

TEST(SimScene, SameSeedGivesABitIdenticalCloud) {
  const picoflexx::Sensor sensor({}, {}, picoflexx::use_case("MODE_9_5FPS_2000"));
  auto render = [&](std::uint64_t seed) {
    auto w = World::generate(bin_spec(seed));
    return picoflexx::render_world(sensor, w->meshes(), w->truth().X_WC, w->truth().spec.id(), seed);
  };
  const Cloud a = render(5), b = render(5), c = render(6);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.points.data(), b.points.data(), a.size() * sizeof(Eigen::Vector3f)), 0);
  EXPECT_EQ(std::memcmp(a.noise.data(), b.noise.data(), a.size() * sizeof(float)), 0);
  EXPECT_NE(std::memcmp(a.points.data(), c.points.data(), a.size() * sizeof(Eigen::Vector3f)), 0);
  EXPECT_EQ(a.origin, "sim:bin:small_towel:default:5");
}

TEST(SimScene, SheetPointsNameWhereANodeLiesOnTheFlatCloth) {
  const auto shirt = cloth_kind("shirt");  // 0.6 x 0.6 m, 61 x 61 nodes
  const auto centre = sheet_point(shirt, 30 * 61 + 30);
  EXPECT_NEAR(centre.u_m, 0.0, 1e-9);
  EXPECT_NEAR(centre.from_edge_m, 0.30, 1e-9);
  EXPECT_NEAR(centre.farthest_corner_m, std::hypot(0.3, 0.3), 1e-9);
  const auto corner = sheet_point(shirt, 0);
  EXPECT_NEAR(corner.from_edge_m, 0.0, 1e-9);
  EXPECT_NEAR(corner.farthest_corner_m, std::hypot(0.6, 0.6), 1e-9);
  const auto edge_middle = sheet_point(shirt, 30);  // the middle of the first row
  EXPECT_NEAR(edge_middle.u_m, 0.0, 1e-9);
  EXPECT_NEAR(edge_middle.v_m, -0.3, 1e-9);
  EXPECT_NEAR(edge_middle.farthest_corner_m, std::hypot(0.6, 0.3), 1e-9);
  EXPECT_THROW(sheet_point(shirt, 61 * 61), crease::Error);
  EXPECT_THROW(sheet_point(shirt, -1), crease::Error);

  // The world's mesh numbers its nodes the same way: in a settled towel (0.5 x 0.3 m), nodes one
  // step apart on the sheet stay about 10 mm apart, while the first node of a row is far from the
  // last of the row before (the index does not wrap along the width).
  auto world = World::generate(bin_spec(3, "towel"));
  const auto& n = world->truth().cloth_nodes.at(0);
  const auto towel = cloth_kind("towel");
  double worst_neighbour = 0, mean_wrap = 0;
  int wraps = 0;
  for (int k = 0; k + 1 < static_cast<int>(n.size()); ++k) {
    const auto a = sheet_point(towel, k), b = sheet_point(towel, k + 1);
    const double on_sheet = std::hypot(a.u_m - b.u_m, a.v_m - b.v_m);
    const double in_world = (n[k] - n[k + 1]).norm();
    if (on_sheet < 0.011) worst_neighbour = std::max(worst_neighbour, in_world);
    else mean_wrap += in_world, ++wraps;
  }
  EXPECT_EQ(wraps, 30) << "31 rows along the width";
  EXPECT_LT(worst_neighbour, 0.016) << "neighbours on the sheet are neighbours in the mesh";
  EXPECT_GT(mean_wrap / wraps, 0.05) << "a row's end and the next row's start lie a sheet's length apart";
}

TEST(SimScene, DatasetRoundTripRestoresTheSameCloud) {
  auto w = World::generate(bin_spec(8));
  const auto dir = std::filesystem::temp_directory_path() / "crease_test_sim_dataset";
  std::filesystem::remove_all(dir);
  std::vector<Mesh> statics;
  for (const auto& m : w->meshes())
    if (m.name.rfind("cloth_", 0) != 0) statics.push_back(m);
  save_truth(dir.string(), w->truth(), statics);
  const Truth t = load_truth(dir.string());
  EXPECT_EQ(t.spec.id(), w->truth().spec.id());
  ASSERT_EQ(t.cloth_nodes[0].size(), w->truth().cloth_nodes[0].size());
  for (std::size_t i = 0; i < t.cloth_nodes[0].size(); ++i)
    ASSERT_EQ(static_cast<float>(t.cloth_nodes[0][i].z()), static_cast<float>(w->truth().cloth_nodes[0][i].z()));
  const picoflexx::Sensor sensor({}, {}, picoflexx::use_case("MODE_9_5FPS_2000"));
  const Cloud a = picoflexx::render_truth(sensor, w->truth(), 1), b = picoflexx::render_truth(sensor, t, 1);
  EXPECT_EQ(std::memcmp(a.points.data(), b.points.data(), a.size() * sizeof(Eigen::Vector3f)), 0);
  EXPECT_THROW(load_truth((dir / "missing").string()), InputError);
}

TEST(SimScene, DrumClothHangsOverTheLipAndTheEmptyMachineHasNone) {
  SceneSpec s = drum_spec(2);
  auto w = World::generate(s);
  const Truth& t = w->truth();
  ASSERT_TRUE(t.machine);
  const double inside = fraction_inside_drum(*t.machine, t.cloth_nodes[0]);
  const double outside = fraction_outside_machine(*t.machine, t.cloth_nodes[0]);
  std::printf("drum scene: %.0f%% inside, %.0f%% outside, %.1f s\n", 100 * inside, 100 * outside, t.generation_wall_s);
  EXPECT_GE(inside, 0.15);
  EXPECT_GE(outside, 0.10);
  s.kind = SceneKind::drum_empty;
  auto empty = World::generate(s);
  EXPECT_TRUE(empty->truth().cloth_nodes.empty());
  // The camera sees the machine front: most pixels valid, the opening in view.
  const picoflexx::Sensor sensor({}, {}, picoflexx::use_case("MODE_9_5FPS_2000"));
  const Cloud c = picoflexx::render_truth(sensor, t, 1);
  EXPECT_GT(c.count_valid(), c.size() * 8 / 10);
  const Eigen::Vector3d o = t.X_WC.inverse() * t.machine->opening_centre_W;
  const Eigen::Vector2d px = sensor.project(o);
  EXPECT_TRUE(px.x() > 0 && px.x() < 224 && px.y() > 0 && px.y() < 171) << px.transpose();
}

// `crease sim --lower` (lowered_camera): the camera goes straight down by the amount asked and
// turns to look at the point of the front its optical axis met; with the door ring in view it then
// sees the panel under the ring's lower edge that no camera above the edge sees. A scene with no
// machine has no front to look at and is refused, as is a camera facing away from the front.
TEST(SimScene, ALoweredCameraKeepsLookingAtTheSameSpotOfTheFront) {
  SceneSpec s = drum_spec(3);
  s.kind = SceneKind::drum_empty;
  auto w = World::generate(s);
  const Truth& t = w->truth();
  ASSERT_TRUE(t.machine);
  const auto& m = *t.machine;
  auto hit = [&](const Eigen::Isometry3d& X) {
    const Eigen::Vector3d e = X.translation(), a = X.linear().col(2);
    return Eigen::Vector3d(e + a * ((m.opening_centre_W - e).dot(m.front_normal_W) / a.dot(m.front_normal_W)));
  };
  const Eigen::Isometry3d low = lowered_camera(t, 0.2);
  EXPECT_NEAR((low.translation() - t.X_WC.translation() + Eigen::Vector3d(0, 0, 0.2)).norm(), 0.0, 1e-12);
  EXPECT_LT((hit(low) - hit(t.X_WC)).norm(), 1e-9);
  EXPECT_LT((low.linear().transpose() * low.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12) << "still a rotation";
  // Rendered: the panel points 1-4 cm under the ring's lower edge (z = 0.285 m), seen from there.
  const picoflexx::Sensor sensor({}, {}, picoflexx::use_case("MODE_9_5FPS_2000"));
  auto under_the_ring = [&](const Eigen::Isometry3d& X) {
    Truth v = t;
    v.X_WC = X;
    const Cloud c = picoflexx::render_truth(sensor, v, 1);
    int n = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!c.valid(i)) continue;
      const Eigen::Vector3d p = X * c.points[i].cast<double>();
      n += std::abs(p.y()) < 0.01 && std::abs(p.x()) < 0.05 && p.z() < 0.275 && p.z() > 0.245;
    }
    return n;
  };
  const int above = under_the_ring(t.X_WC), below = under_the_ring(low);
  std::printf("panel pixels 1-4 cm under the ring: %d from the door pose (camera z %.2f), %d from 20 cm lower\n", above,
              t.X_WC.translation().z(), below);
  if (t.X_WC.translation().z() > 0.35) EXPECT_LT(above, 20) << "the ring hides it from above";
  EXPECT_GT(below, 100);
  Truth no_machine = t;
  no_machine.machine.reset();
  EXPECT_THROW(lowered_camera(no_machine, 0.2), Error);
  Truth away = t;
  away.X_WC.linear() = away.X_WC.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_THROW(lowered_camera(away, 0.2), Error) << "a camera facing away from the front";
}

// The machine's solid parts, on points whose answer the geometry gives (opening radius 0.15 m,
// drum radius 0.24 m behind a 2 cm panel, door ring 15 mm thick and 7 cm proud).
TEST(SimScene, TheMachineIsSolidInItsPanelCabinetAndRingAndOpenInItsOpeningAndDrum) {
  const MachineGeometry m;  // opening centre at the origin, the front facing +y
  auto solid = [&](double u, double y, double w) { return inside_machine_solid(m, Eigen::Vector3d(u, y, w)); };
  EXPECT_TRUE(solid(0, -0.01, -0.20)) << "the panel under the opening";
  EXPECT_TRUE(solid(0, -0.10, -0.35)) << "the cabinet under the drum";
  EXPECT_TRUE(solid(0.28, -0.10, 0.0)) << "the cabinet beside the drum";
  EXPECT_TRUE(solid(0, 0.03, -0.157)) << "the door ring's lower lip";
  EXPECT_FALSE(solid(0, -0.01, -0.10)) << "the opening";
  EXPECT_FALSE(solid(0, -0.10, -0.20)) << "the drum";
  EXPECT_FALSE(solid(0, 0.01, -0.30)) << "in front of the panel";
  EXPECT_FALSE(solid(0, 0.03, -0.10)) << "inside the door ring";
  EXPECT_FALSE(solid(0.35, -0.10, -0.35)) << "beside the cabinet";
  EXPECT_DOUBLE_EQ(fraction_in_machine_solid(m, {Eigen::Vector3d(0, -0.01, -0.20), Eigen::Vector3d(0, -0.10, -0.20)}), 0.5);
  // Inside the drum is in the drum's volume, not merely behind the front.
  EXPECT_DOUBLE_EQ(fraction_inside_drum(m, {Eigen::Vector3d(0, -0.10, -0.20), Eigen::Vector3d(0, -0.10, -0.35)}), 0.5);
}

// A cloth pressed into the front panel deeper than half its 2 cm (as a 5 N press on a flap, or a
// hanging shirt's pull over the lip, left them in the loop) comes back out of the front, not out
// of the back: Bullet alone pushes such nodes out of the nearer face, and behind the panel under
// the drum they fell to the ground inside the cabinet (docs/09, "The machine leaked").
TEST(SimScene, ClothPressedIntoTheFrontPanelComesBackOutOfTheFront) {
  SceneSpec s = drum_spec(3);
  s.kind = SceneKind::drum_empty;
  Truth t = World::generate(s)->truth();
  ASSERT_TRUE(t.machine);
  const auto& m = *t.machine;
  // A small towel (31 x 31 nodes): 15 rows upright 14 mm into the panel under the drum (6 mm
  // from its back face), the other 16 lying forward on the ground in front of the machine.
  std::vector<Eigen::Vector3d> nodes;
  for (int iy = 0; iy < 31; ++iy)
    for (int ix = 0; ix < 31; ++ix) {
      const double u = -0.15 + 0.01 * ix;
      const Eigen::Vector3d local = iy < 15 ? Eigen::Vector3d(u, -0.014, -0.27 - 0.01 * iy) : Eigen::Vector3d(u, 0.006 + 0.01 * (iy - 15), -0.441);
      nodes.push_back(m.opening_centre_W + m.X_WM.linear() * local);
    }
  t.cloth_names = {"small_towel"};
  t.cloth_nodes = {nodes};
  ASSERT_GT(fraction_in_machine_solid(m, nodes), 0.45) << "the upright rows start inside the panel";
  auto w = World::restore(t);
  w->step(120);  // 0.5 s
  const auto after = w->cloth_nodes()[0];
  int behind = 0;
  for (const auto& x : after)
    if ((x - m.opening_centre_W).dot(m.front_normal_W) < -m.panel_thickness_m) ++behind;
  EXPECT_EQ(fraction_in_machine_solid(m, after), 0.0);
  EXPECT_EQ(behind, 0) << "nodes went out of the panel's back face into the cabinet";
}

// Judge validation on scripted grasps whose outcome a roboticist predicts (scenes 100-103; the
// figures in the notes come from `crease judge --validate` on seeds 500+, which no test uses).
TEST(GraspJudge, ScriptedGraspsSeparateAsARoboticistExpects) {
  std::map<ScriptedClass, std::pair<int, int>> tally;  // successes, trials
  int few_slipped = 0, empty_anchored = 0, kinematic_few_ok = 0, kinematic_few_n = 0;
  for (int k = 0; k < trials(); ++k) {
    const auto truth = cached_scene(bin_spec(100 + static_cast<std::uint64_t>(k), "towel"));
    for (const auto kind : scripted_classes()) {
      const auto g = scripted_grasp(*truth, kind, 0);
      if (!g) continue;
      JudgeParams params;
      params.max_pinched_nodes = g->max_pinched_nodes;
      const auto o = judge_grasp(*truth, g->pose_W, params);
      tally[kind].first += o.success;
      ++tally[kind].second;
      if (kind == ScriptedClass::few_nodes) {
        few_slipped += o.slipped;
        EXPECT_LE(o.anchored_nodes, 2);
        if (k == 0) {  // the earlier, kinematic judge: a pinch never slips
          params.pinch_model = PinchModel::kinematic;
          kinematic_few_ok += judge_grasp(*truth, g->pose_W, params).success;
          ++kinematic_few_n;
        }
      }
      if (kind == ScriptedClass::empty) empty_anchored += o.anchored_nodes;
      std::printf("scene %s %-18s %s: %s (%d nodes, face-on %.1f, hold %.2f N, load %.2f N)\n", truth->spec.id().c_str(),
                  scripted_class_name(kind), g->where.c_str(), o.reason.c_str(), o.anchored_nodes, o.pinch_face_on,
                  std::isfinite(o.hold_capacity_N) ? o.hold_capacity_N : -1.0, o.peak_load_N);
    }
  }
  auto [across_ok, across_n] = tally[ScriptedClass::ridge_across];
  auto [along_ok, along_n] = tally[ScriptedClass::ridge_along];
  auto [few_ok, few_n] = tally[ScriptedClass::few_nodes];
  auto [empty_ok, empty_n] = tally[ScriptedClass::empty];
  const int flat_ok = tally[ScriptedClass::flat].first + tally[ScriptedClass::edge].first;
  const int flat_n = tally[ScriptedClass::flat].second + tally[ScriptedClass::edge].second;
  std::printf("judge validation: across %d/%d, along %d/%d, flat+edge %d/%d, one-node %d/%d, empty %d/%d\n", across_ok, across_n, along_ok,
              along_n, flat_ok, flat_n, few_ok, few_n, empty_ok, empty_n);
  ASSERT_GE(across_n, trials() - 1) << "too few ridges found to judge";
  EXPECT_GE(across_ok * 2, across_n) << "most grasps across a ridge crest succeed";
  EXPECT_GT(across_ok, along_ok) << "closing along the crest must do worse than across it";
  EXPECT_LE(along_ok * 2, along_n) << "closing along the crest fails at least half the time (crumpled heaps can be taken either way)";
  ASSERT_GT(flat_n, 0) << "no flat single layer or edge found to test on";
  EXPECT_EQ(flat_ok, 0) << "a parallel gripper cannot pinch a flat single layer from above";
  EXPECT_EQ(few_ok, 0) << "a one-node pinch never lifts a towel";
  EXPECT_EQ(few_slipped, few_n) << "it slips out under the towel's weight";
  EXPECT_EQ(empty_ok, 0);
  EXPECT_EQ(empty_anchored, 0) << "an empty grasp holds nothing";
  EXPECT_EQ(kinematic_few_ok, kinematic_few_n) << "the kinematic model is the one that cannot feel the pinch (kept to compare)";
}

TEST(GraspJudge, PinchModelNamesRoundTrip) {
  EXPECT_EQ(pinch_model_from_name(pinch_model_name(PinchModel::kinematic)), PinchModel::kinematic);
  EXPECT_EQ(pinch_model_from_name("force_limited"), PinchModel::force_limited);
  try {
    pinch_model_from_name("magnetic");
    FAIL() << "an unknown pinch model must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("force_limited, kinematic"), std::string::npos) << e.what();
  }
}

// The hold capacity on worked values: nothing below the bite where the pads start to clamp,
// the whole squeeze (2 x friction x grip force) from the full bite on, smoothstep between.
TEST(GraspJudge, PinchCapacityRisesFromASliverToTheWholeSqueeze) {
  JudgeParams p;  // bite 2.0 -> 2.6 face-on cells, friction 0.5, grip 20 N
  EXPECT_DOUBLE_EQ(pinch_capacity_N(0.0, p), 0.0);
  EXPECT_DOUBLE_EQ(pinch_capacity_N(2.0, p), 0.0) << "one or two cells, or an edge-on sheet, pull out";
  EXPECT_NEAR(pinch_capacity_N(2.3, p), 10.0, 1e-9) << "half-way: half the squeeze";
  EXPECT_NEAR(pinch_capacity_N(2.6, p), 20.0, 1e-9);
  EXPECT_NEAR(pinch_capacity_N(9.0, p), 20.0, 1e-9) << "the gripper's squeeze is the ceiling";
  double last = -1;
  for (double b = 0; b <= 3; b += 0.05) {
    EXPECT_GE(pinch_capacity_N(b, p), last - 1e-12) << "more bite never holds less (b = " << b << ")";
    last = pinch_capacity_N(b, p);
  }
  p.pad_friction = 0.25;
  EXPECT_NEAR(pinch_capacity_N(3.0, p), 10.0, 1e-9) << "Coulomb: capacity scales with friction";
}

// The force-limited descent stops where the tips press `descent_force_limit_N` on resting cloth
// (the planner's press_force). Straight down onto the top of a two-cloth pile, a 5 N press sinks
// the tips further than a 2 N one, and each descent ends at the force it was given.
TEST(GraspJudge, AHarderPressSinksTheTipsIntoThePile) {
  SceneSpec spec;
  spec.kind = SceneKind::bin;
  spec.cloths = {"small_towel", "towel"};
  spec.seed = 21;
  const auto truth = cached_scene(spec);
  Eigen::Vector3d top(0, 0, -1);
  for (const auto& cloth : truth->cloth_nodes)
    for (const auto& x : cloth)
      if (x.z() > top.z()) top = x;
  JudgeParams soft, firm;
  soft.lift_height_m = firm.lift_height_m = 0.2;
  soft.descent_force_limit_N = 2.0;
  firm.descent_force_limit_N = 5.0;
  const GraspPose g = down_at(top, truth->bin->X_WB.linear().col(0));
  const auto a = judge_grasp(*truth, g, soft), b = judge_grasp(*truth, g, firm);
  std::printf("2 N: tips %.1f mm above the floor, %.2f N, %d layers, bite %.2f; 5 N: %.1f mm, %.2f N, %d layers, bite %.2f\n",
              1e3 * a.tip_height_m, a.descent_force_N, a.pinched_layers, a.pinch_face_on, 1e3 * b.tip_height_m, b.descent_force_N,
              b.pinched_layers, b.pinch_face_on);
  ASSERT_GT(height(*truth, top), 0.02) << "the top of the pile is not above the floor: nothing to press into";
  EXPECT_TRUE(a.descent_force_stop) << "the 2 N descent should end on the pile, by force";
  EXPECT_TRUE(b.descent_force_stop) << "the 5 N descent should end on the pile, by force";
  EXPECT_GE(a.descent_force_N, 2.0);
  EXPECT_GE(b.descent_force_N, 5.0);
  EXPECT_LT(b.tip_height_m, a.tip_height_m - 0.001) << "pressing harder stopped no lower";
  EXPECT_GT(b.pinched_layers, a.pinched_layers) << "the deeper tips take more of the layers under the top between the pads";
}

// The other side of pressing: a towel lying folded flat on the bin floor has no fold standing up
// for the tips to sink beside. Pressed at 10 N the tips go lower than at 2 N, but the pads still
// clamp the sheet edge-on (a bite under bite_min) and it slips: the judge does not reward force
// for its own sake (the 323 retries of docs/09 held at 10 N on low waves, not on a flat sheet).
TEST(GraspJudge, PressingHardDoesNotPinchATowelLyingFlat) {
  SceneSpec spec;
  spec.kind = SceneKind::bin_flat;
  spec.cloths = {"towel"};
  spec.seed = 1;
  const auto truth = cached_scene(spec);
  const auto& nodes = truth->cloth_nodes[0];
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& x : nodes) centre += x;
  centre /= static_cast<double>(nodes.size());
  Eigen::Vector3d middle = nodes[0];
  for (const auto& x : nodes)
    if ((x - centre).head<2>().norm() < (middle - centre).head<2>().norm()) middle = x;
  JudgeParams light, hard;
  light.lift_height_m = hard.lift_height_m = 0.3;
  hard.descent_force_limit_N = 10.0;
  const GraspPose g = down_at(middle, truth->bin->X_WB.linear().col(0));
  const auto a = judge_grasp(*truth, g, light), b = judge_grasp(*truth, g, hard);
  std::printf("2 N: tips %.1f mm, bite %.2f; 10 N: tips %.1f mm, %.1f N, bite %.2f\n", 1e3 * a.tip_height_m, a.pinch_face_on,
              1e3 * b.tip_height_m, b.descent_force_N, b.pinch_face_on);
  ASSERT_LT(height(*truth, middle), 0.04) << "the towel does not lie flat: not the case this test poses";
  EXPECT_GE(b.descent_force_N, 10.0) << "the descent did not press 10 N";
  EXPECT_LT(b.tip_height_m, a.tip_height_m - 0.002) << "pressing harder stopped no lower";
  EXPECT_GT(b.anchored_nodes, 0) << "the pads closed on nothing: not the case this test poses";
  EXPECT_LT(b.pinch_face_on, hard.bite_min);
  EXPECT_FALSE(b.success);
  EXPECT_FALSE(a.success);
}

// Where on its sheet the pinch holds (JudgeOutcome::pinch_from_edge_m), on a known answer: a
// towel crumpled in the bin, grasped straight down at a top node in a single-layer patch near the
// sheet's edge and at one in the sheet's middle. The pinch holds the sheet within a few nodes of
// the target (the patch is one layer), so the judge must report each target's own distance from
// the edge to within 3 cm, and tell the two apart. The loop's summary counts picks near the edge
// with it (they slip and hang out about three times as often, docs/09).
TEST(GraspJudge, ReportsWhereOnTheSheetThePinchHolds) {
  const auto truth = cached_scene(bin_spec(3, "towel"));
  const auto& nodes = truth->cloth_nodes[0];
  const ClothKind kind = cloth_kind("towel");
  const int nx = static_cast<int>(std::lround(kind.length_m / kClothNodeSpacing)) + 1;
  // A target: a node in a single-layer patch (every node within 2.5 cm across, above or below it,
  // is within 4 cm of it on the sheet), away from the bin's walls.
  auto single_layer = [&](int n) {
    const Eigen::Vector3d q = truth->bin->X_WB.inverse() * nodes[n];
    if (std::abs(q.x()) > truth->bin->inner_length_m / 2 - 0.06 || std::abs(q.y()) > truth->bin->inner_width_m / 2 - 0.06) return false;
    for (std::size_t m = 0; m < nodes.size(); ++m) {
      if ((nodes[m] - nodes[n]).head<2>().norm() > 0.025) continue;
      const double on_sheet = kClothNodeSpacing * std::hypot(static_cast<int>(m) % nx - n % nx, static_cast<int>(m) / nx - n / nx);
      if (on_sheet > 0.04) return false;
    }
    return true;
  };
  int near = -1, middle = -1;
  for (int n = 0; n < static_cast<int>(nodes.size()); ++n) {
    const double e = sheet_point(kind, n).from_edge_m;
    if (e > 0.03 || e < 0.01 || (near >= 0 && nodes[n].z() < nodes[near].z()) || !single_layer(n)) continue;
    near = n;
  }
  for (int n = 0; n < static_cast<int>(nodes.size()); ++n) {
    const double e = sheet_point(kind, n).from_edge_m;
    if (e < 0.10 || (middle >= 0 && nodes[n].z() < nodes[middle].z()) || !single_layer(n)) continue;
    middle = n;
  }
  ASSERT_GE(near, 0) << "no single-layer top near the towel's edge in this bin: not the case this test poses";
  ASSERT_GE(middle, 0) << "no single-layer top in the towel's middle in this bin: not the case this test poses";
  JudgeParams p;
  p.lift_height_m = 0.2;  // where it holds is known when the jaws close; the lift only has to start
  double reported[2];
  for (const int n : {near, middle}) {
    const double truth_from_edge = sheet_point(kind, n).from_edge_m;
    const auto o = judge_grasp(*truth, down_at(nodes[n], truth->bin->X_WB.linear().col(0)), p);
    std::printf("node %d, %.0f mm from the edge: the pinch holds node %d, %.0f mm from it (%d anchored)\n", n, 1e3 * truth_from_edge,
                o.pinched_nodes.empty() ? -1 : o.pinched_nodes.front().second, 1e3 * o.pinch_from_edge_m, o.anchored_nodes);
    ASSERT_GT(o.anchored_nodes, 0) << "the pads closed on nothing at node " << n;
    ASSERT_TRUE(std::isfinite(o.pinch_from_edge_m));
    EXPECT_NEAR(o.pinch_from_edge_m, truth_from_edge, 0.03) << "node " << n;
    reported[n == middle] = o.pinch_from_edge_m;
  }
  EXPECT_LT(reported[0], reported[1] - 0.05) << "the pinch near the edge and the one in the middle look alike";
  const auto empty = judge_grasp(*truth, down_at(truth->bin->X_WB * Eigen::Vector3d(0, 0, 0.5), truth->bin->X_WB.linear().col(0)), p);
  EXPECT_EQ(empty.anchored_nodes, 0);
  EXPECT_TRUE(std::isnan(empty.pinch_from_edge_m)) << "nothing pinched, yet a place on the sheet";
}

TEST(GraspJudge, FingersHittingTheWallAreReportedAndFail) {
  const auto world = World::generate(bin_spec(4));
  const Truth& t = world->truth();
  // Straight down onto the top of a wall, both fingers over it (closing along the wall).
  const Eigen::Vector3d wall_top = t.bin->X_WB * Eigen::Vector3d(t.bin->inner_length_m / 2 + t.bin->wall_m / 2, 0, t.bin->rim_z);
  const auto o = judge_grasp(t, down_at(wall_top, t.bin->X_WB.linear().col(0)), JudgeParams{});
  EXPECT_TRUE(o.collision_before_close);
  EXPECT_FALSE(o.success);
  EXPECT_NE(o.collision_with.find("bin_wall"), std::string::npos) << o.collision_with;
  GraspPose bad;
  bad.rotation = Eigen::Matrix3d::Zero();
  EXPECT_THROW(judge_grasp(t, bad, JudgeParams{}), InputError);
}

// Recovery: grasp the end of the cloth hanging in front of the machine from below (jaws
// closing parallel to the panel), carry it to the opening and push it into the drum.
TEST(GraspJudge, RecoveryPushesTheHangingEndIntoTheDrum) {
  SceneSpec s = drum_spec(2);
  const Truth t = *cached_scene(s);
  const auto& m = *t.machine;
  const auto& n = t.cloth_nodes[0];
  // A hanging node a few cm below the lip, so the hand fits under it above the ground.
  std::size_t low = n.size();
  const double want_z = m.opening_centre_W.z() - m.opening_radius_m - 0.05;
  for (std::size_t i = 0; i < n.size(); ++i)
    if ((n[i] - m.opening_centre_W).dot(m.front_normal_W) > 0.003 &&
        (low == n.size() || std::abs(n[i].z() - want_z) + std::abs(n[i].x()) < std::abs(n[low].z() - want_z) + std::abs(n[low].x())))
      low = i;
  ASSERT_LT(low, n.size()) << "nothing hangs out";
  Eigen::Vector3d at = n[low];
  at.y() = std::max(at.y(), 0.0) + 0.012;  // pads clear of the panel
  // A sheet is taken from below, the jaws closing through it front to back; a rope (a gathered
  // strip, drum/hanging_1) as the paper's frame takes a vertical wrinkle: approach toward the
  // front, sliding along the rope, the jaws closing across it, at the rope's centre.
  GraspPose pose = GraspPose::from_axes(at, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY());
  if (t.hanging == "rope") {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    int count = 0;
    for (const auto& p : n)
      if ((p - m.opening_centre_W).dot(m.front_normal_W) > 0.003 && std::abs(p.z() - n[low].z()) < 0.02) centre += p, ++count;
    ASSERT_GT(count, 0);
    pose = GraspPose::from_axes(centre / count, -m.front_normal_W, Eigen::Vector3d::UnitZ());
  }
  JudgeParams params;
  params.approach_distance_m = 0.08;
  const auto o = judge_grasp(t, pose, params);
  std::printf("recovery (%s): %s; inside %.0f%% -> %.0f%%, outside after %.0f%%, %d nodes held, %.1f s\n", t.hanging.c_str(), o.reason.c_str(),
              100 * o.inside_before, 100 * o.inside_after, 100 * o.outside_after, o.anchored_nodes, o.wall_s);
  EXPECT_EQ(o.task, "recovery");
  EXPECT_GT(o.anchored_nodes, 0);
  EXPECT_TRUE(o.success) << o.reason;
  EXPECT_GT(o.inside_after, o.inside_before);
  // Empty: in front of the machine, away from the cloth.
  const Eigen::Vector3d air = m.opening_centre_W + Eigen::Vector3d(0.22, 0.15, 0.25);
  const auto e = judge_grasp(t, GraspPose::from_axes(air, -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()), JudgeParams{});
  EXPECT_FALSE(e.success);
  EXPECT_EQ(e.anchored_nodes, 0);
}

// The door step's press (pipelines/tasks/recover.yaml): jaws that come at a sheet
// hanging flat off the panel face-on find little to close across; touching it lightly (2 N,
// tips 1.5 cm past the target) they pinch a sliver that slips; pressed toward the panel (5 N,
// 4 cm past) the closing pads buckle the sheet between them and pinch it face-on. Seed 19 hangs
// such a sheet. The generated scenes change with the machine's physics (session 20: the panel
// stopped leaking, seed 6 -> 9; session 21: the lip got its friction back, 9 is now a rope). Of
// seeds 9-19 on the frictional lip, four hang a sheet: on 11 and 14 both touches push it in, on 12
// both slip, on 19 only the press holds. (Not every hanging cloth gains: docs/09.)
TEST(GraspJudge, PressingAHangingSheetTowardThePanelPinchesItFaceOn) {
  const Truth t = *cached_scene(drum_spec(19));
  ASSERT_EQ(t.hanging, "sheet");
  const auto& m = *t.machine;
  const Eigen::Vector3d O = m.opening_centre_W, n = m.front_normal_W;
  std::vector<Eigen::Vector3d> below;
  for (const auto& x : t.cloth_nodes[0])
    if ((x - O).dot(n) > 0.005 && x.z() < O.z() - m.opening_radius_m - 0.02) below.push_back(x);
  ASSERT_GT(below.size(), 20u) << "the sheet does not hang below the lip";
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& x : below) mean += x;
  mean /= static_cast<double>(below.size());
  Eigen::Vector3d at = below.front();
  for (const auto& x : below)
    if ((x - mean).norm() < (at - mean).norm()) at = x;
  const GraspPose face_on = GraspPose::from_axes(at, -n, Eigen::Vector3d::UnitX());
  JudgeParams light, pressed;
  pressed.descent_force_limit_N = 5.0;
  pressed.depth_below_target_m = 0.04;
  const auto a = judge_grasp(t, face_on, light), b = judge_grasp(t, face_on, pressed);
  std::printf("hanging sheet, face-on: light %s (bite %.2f); pressed %s (bite %.2f, %d nodes)\n", a.reason.c_str(), a.pinch_face_on,
              b.reason.c_str(), b.pinch_face_on, b.anchored_nodes);
  EXPECT_FALSE(a.success) << a.reason;
  EXPECT_TRUE(a.slipped) << "the light touch pinches a sliver that lets go";
  EXPECT_TRUE(b.success) << b.reason;
  EXPECT_FALSE(b.slipped);
  EXPECT_GT(b.pinch_face_on, 2 * a.pinch_face_on) << "the press bites the sheet face-on";
  EXPECT_GT(b.inside_after, b.inside_before + 0.3);
}

// A generated hanging cloth bunched into a rope (motions.cpp gather_into_rope) keeps its pleats:
// the generator gives it a set (its bending links rest in the gathered shape), and the judge's
// restored copy rests in the shape it is restored in. Seed 4 draws a rope: narrow below the lip
// like drum/hanging_1 (3-5 cm; a sheet hanging out of this machine is 9-30 cm), named in the
// scene folder, and still in place a second after the restore.
TEST(SimScene, HangingRopeIsNarrowAndKeepsItsShapeThroughSaveAndRestore) {
  SceneSpec s = drum_spec(4);
  auto w = World::generate(s);
  const Truth& t = w->truth();
  ASSERT_EQ(t.hanging, "rope");
  // The 5-95% spread across the front, per 5 cm band of height below the lip, median.
  const auto& m = *t.machine;
  const Eigen::Vector3d across = m.front_normal_W.cross(Eigen::Vector3d::UnitZ()).normalized();
  auto width_below_lip = [&](const std::vector<Eigen::Vector3d>& nodes) {
    std::map<int, std::vector<double>> bands;
    for (const auto& p : nodes)
      if ((p - m.opening_centre_W).dot(m.front_normal_W) > 0.005 && p.z() < m.opening_centre_W.z() - m.opening_radius_m - 0.02)
        bands[static_cast<int>(std::floor(p.z() / 0.05))].push_back(p.dot(across));
    std::vector<double> widths;
    for (auto& [band, xs] : bands) {
      if (xs.size() < 6) continue;
      std::sort(xs.begin(), xs.end());
      widths.push_back(xs[xs.size() * 95 / 100] - xs[xs.size() * 5 / 100]);
    }
    if (widths.empty()) return std::nan("");
    std::sort(widths.begin(), widths.end());
    return widths[widths.size() / 2];
  };
  const double width = width_below_lip(t.cloth_nodes[0]);
  const auto dir = std::filesystem::temp_directory_path() / "crease_test_sim_rope";
  std::filesystem::remove_all(dir);
  save_truth(dir.string(), t, {});
  const Truth loaded = load_truth(dir.string());
  EXPECT_EQ(loaded.hanging, "rope");
  auto r = World::restore(loaded);
  r->step(static_cast<int>(1.0 / World::kStep));
  const auto after = r->cloth_nodes()[0];
  double moved = 0;
  for (std::size_t i = 0; i < after.size(); ++i) moved += (after[i] - loaded.cloth_nodes[0][i]).norm();
  moved /= static_cast<double>(after.size());
  const double width_after = width_below_lip(after);
  std::printf("rope: width below the lip %.3f m, %.3f m a second after the restore (mean node motion %.4f m)\n", width, width_after, moved);
  EXPECT_LT(width, 0.10);
  EXPECT_LT(width_after, 0.10);
  EXPECT_LT(moved, 0.05);
}
