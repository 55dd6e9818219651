// The recovery task's segmentation (plugins/segmenters/drum_registration): model IO, the
// registration (cold, warm, known pose) and the difference map, on simulated machine scenes
// whose truth is known. Scene counts: CREASE_RECOVERY_EMPTY (empty machines, default 8) and
// CREASE_RECOVERY_HANGING (with a hanging cloth, default 2; each costs 10-70 s to generate).
#include <cloud_io.hpp>
#include <common/ring_check.hpp>
#include <crease/error.hpp>
#include <crease/machine/registration.hpp>
#include <crease/picoflexx/simulated.hpp>
#include <crease/pipeline.hpp>
#include <crease/result.hpp>
#include <crease/sim/scene.hpp>
#include <crease/sim/judge.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <limits>
#include <fstream>
#include <unistd.h>

using namespace crease;
namespace fs = std::filesystem;

namespace {
int env_count(const char* name, int def) {
  const char* v = std::getenv(name);
  return v ? std::max(1, std::atoi(v)) : def;
}

const std::string kModel = std::string(CREASE_BUILD_DIR) + "/share/crease/models/sim_machine/sim_machine.pcd";

machine::MachineModel sim_model() { return machine::load_model(kModel); }

// The registration's parameters: the defaults, or another global step for comparisons
// (CREASE_REGISTRATION_GLOBAL=plane_opening|plane_template|fpfh_scp).
machine::RegistrationParams registration_params() {
  machine::RegistrationParams p;
  if (const char* g = std::getenv("CREASE_REGISTRATION_GLOBAL")) p.global_method = g;
  if (const char* m = std::getenv("CREASE_MIN_SLIDE_CONSTRAINT")) p.min_slide_constraint = std::atof(m);
  return p;
}

// Truth X_CM of a simulated scene: the machine frame M in the camera.
Eigen::Isometry3d truth_X_CM(const sim::Truth& t) { return t.X_WC.inverse() * t.machine->X_WM; }

Cloud render(const sim::Truth& t, std::uint64_t seed) {
  const picoflexx::Sensor sensor(picoflexx::Intrinsics{}, picoflexx::NoiseModel{}, picoflexx::use_case("MODE_9_5FPS_2000"));
  return picoflexx::render_truth(sensor, t, seed);
}

// The sim machine's model as the loop used it before session 32: the 16 captures from the door
// pose (seeds 1000-1015) fused without carving, with the shipped model's geometry. Its skirt of
// mixed pixels under the lower lip is the model the known answers below were found with.
machine::MachineModel uncarved_sim_model() {
  machine::MachineModel m = sim_model();
  std::vector<machine::Capture> captures;
  for (std::uint64_t seed = 1000; seed < 1016; ++seed) {
    sim::SceneSpec spec;
    spec.kind = sim::SceneKind::drum_empty;
    spec.seed = seed;
    const auto t = sim::cached_scene(spec);
    captures.push_back({render(*t, seed), t->machine->X_WM.inverse() * t->X_WC});
  }
  auto fused = machine::fuse_captures(captures, 0.004, 0.0);
  m.points = std::move(fused.points);
  m.reflectance = std::move(fused.reflectance);
  return m;
}

// `descriptor` (relative to the source tree) with its machine model replaced by the one saved at
// `model_pcd`, written next to it in `dir`, its includes made absolute.
// A copy of a shipped descriptor in `dir` (as `name`, default its own file name) with `from`
// replaced by `to` and its includes made absolute.
fs::path with_replaced(const std::string& descriptor, const std::string& from, const std::string& to, const fs::path& dir,
                       const std::string& name = "") {
  const fs::path original = fs::path(CREASE_SOURCE_DIR) / descriptor;
  std::ifstream in(original);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto m = text.find(from);
  if (m == std::string::npos) throw Error(descriptor + " does not say '" + from + "'");
  text.replace(m, from.size(), to);
  for (std::size_t at = 0; (at = text.find("include: ", at)) != std::string::npos;) {
    at += 9;
    const auto end = text.find_first_of(" \n", at);
    const std::string rel = text.substr(at, end - at);
    const std::string abs = fs::weakly_canonical(original.parent_path() / rel).string();
    text.replace(at, rel.size(), abs);
  }
  const fs::path out = dir / (name.empty() ? original.filename().string() : name);
  std::ofstream(out) << text;
  return out;
}

fs::path with_model(const std::string& descriptor, const fs::path& model_pcd, const fs::path& dir) {
  return with_replaced(descriptor, "model: sim_machine", "model: " + model_pcd.string(), dir);
}

Eigen::Isometry3d perturb(const Eigen::Isometry3d& X, double metres, double degrees, int k) {
  Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d axis = Eigen::Vector3d(std::sin(k * 1.3), std::cos(k * 0.7), std::sin(k * 2.1) + 0.3).normalized();
  E.linear() = Eigen::AngleAxisd(degrees * M_PI / 180, axis).toRotationMatrix();
  E.translation() = Eigen::Vector3d(std::cos(k * 0.9), std::sin(k * 1.7), std::cos(k * 2.3)).normalized() * metres;
  return X * E;
}

struct Tally {
  int n = 0, within = 0, refused = 0, accepted_wrong = 0, looked = 0;
  double worst_t = 0, worst_r = 0, ms = 0, sum_t = 0, sum_r = 0;
  void add(const machine::MachineModel& m, const machine::RegistrationResult& r, const Eigen::Isometry3d& truth, double total_ms) {
    ++n;
    const auto [dt, dr] = machine::pose_error(m, r.X_CM, truth);
    within += r.ok && dt < 0.005 && dr < M_PI / 180;
    refused += !r.ok;
    accepted_wrong += r.ok && !(dt < 0.005 && dr < M_PI / 180);
    if (std::getenv("CREASE_TEST_VERBOSE"))
      std::cout << "  " << r.mode << (r.fell_back ? " (fell back)" : "") << ": ok " << r.ok << ", " << dt * 1000 << " mm, " << dr * 180 / M_PI
                << " deg, fitness " << r.fitness << ", see-through " << r.see_through << ", slide " << r.slide_constraint << ", " << r.features_ms << "+" << r.global_ms << "+" << r.icp_ms
                << " ms " << r.reason << "\n";
    worst_t = std::max(worst_t, dt), worst_r = std::max(worst_r, dr);
    sum_t += dt, sum_r += dr;
    ms += total_ms;
  }
  std::string str() const {
    return std::to_string(within) + "/" + std::to_string(n) + " within 5 mm and 1 deg, " + std::to_string(refused) + " refused, " +
           std::to_string(accepted_wrong) + " accepted but wrong; worst " + std::to_string(worst_t * 1000).substr(0, 5) +
           " mm, " + std::to_string(worst_r * 180 / M_PI).substr(0, 5) + " deg; mean error " + std::to_string(sum_t / std::max(1, n) * 1000).substr(0, 5) + " mm, " +
           std::to_string(sum_r / std::max(1, n) * 180 / M_PI).substr(0, 5) + " deg; mean " + std::to_string(ms / std::max(1, n)).substr(0, 6) + " ms";
  }
};
}  // namespace

TEST(MachineModel, SidecarRoundTripAndStrictErrors) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  const auto m = sim_model();
  EXPECT_GT(m.points.size(), 10000u);
  ASSERT_TRUE(m.X_WM.has_value());
  EXPECT_NEAR(m.front.normal.dot(m.drum_axis), -1.0, 1e-9);
  const fs::path dir = fs::temp_directory_path() / "crease_model_test";
  fs::create_directories(dir);
  machine::save_model((dir / "m.pcd").string(), m);
  const auto back = machine::load_model((dir / "m.pcd").string());
  EXPECT_EQ(back.points.size(), m.points.size());
  EXPECT_LT((back.drum_centre - m.drum_centre).norm(), 1e-6);
  EXPECT_LT((back.X_WM->translation() - m.X_WM->translation()).norm(), 1e-6);
  // The reflectance (crease model fused it from the captures' intensity) round-trips, rounded to
  // the PCD's 16-bit intensity; the albedos of the simulated machine show in it (ring 0.25, drum
  // 0.45, panel 0.7: about 450 units per unit albedo at this sensor's gain); without it, none.
  ASSERT_EQ(m.reflectance.size(), m.points.size());
  ASSERT_EQ(back.reflectance.size(), m.points.size());
  std::size_t off = 0;
  for (std::size_t i = 0; i < m.points.size(); ++i) off += std::abs(back.reflectance[i] - m.reflectance[i]) > 0.5f;
  EXPECT_EQ(off, 0u);
  {
    std::vector<float> seen;
    for (const float r : m.reflectance)
      if (r > 0) seen.push_back(r);
    ASSERT_GT(seen.size(), m.points.size() / 2);
    std::sort(seen.begin(), seen.end());
    EXPECT_NEAR(seen[seen.size() / 10], 450 * 0.25, 40) << "the ring and the drum, darkest";
    EXPECT_NEAR(seen[seen.size() * 9 / 10], 450 * 0.7, 40) << "the panel, brightest";
  }
  {
    machine::MachineModel plain = m;
    plain.reflectance.clear();
    machine::save_model((dir / "plain.pcd").string(), plain);
    EXPECT_TRUE(machine::load_model((dir / "plain.pcd").string()).reflectance.empty());
  }
  // A sidecar with an unknown key and a bad list: both reported, with file and key.
  {
    std::ofstream f(dir / "m.yaml");
    f << "crease_machine_model: 1\nfront_plane: [0, 1, 0]\nopening_centre: [0, 0, 0]\nopening_radius: 0.15\n"
         "drum_centre: [0, -0.2, 0]\ndrum_axis: [0, -1, 0]\ncolour: red\n";
  }
  try {
    machine::load_model((dir / "m.pcd").string());
    FAIL() << "a broken sidecar was accepted";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("m.yaml:2"), std::string::npos) << msg;
    EXPECT_NE(msg.find("front_plane"), std::string::npos) << msg;
    EXPECT_NE(msg.find("colour"), std::string::npos) << msg;
  }
  fs::remove(dir / "m.yaml");
  EXPECT_THROW(machine::load_model((dir / "m.pcd").string()), InputError);  // geometry required, none beside it
  EXPECT_NO_THROW(machine::load_model((dir / "m.pcd").string(), false));
  EXPECT_THROW(machine::find_model("no_such_machine"), InputError);
  fs::remove_all(dir);
}

// Free-space carving (machine::seen_through, `crease model --carve`) on captures of the empty
// machine, where the truth is known: the simulated machine has nothing proud of its panel under
// the door ring's lower edge (the ring ends 16.5 cm under the opening centre, 7 cm proud). Fused
// as captured, the sensor's mixed pixels at the ring's edge leave a skirt of points in the air
// there, 1.5-5 cm proud, where the loop's drapes over the lip lie (session 32: the door step took
// them for the machine). Carved, the skirt is gone and the panel's own points stay. Seeds 3000-3011
// (eight from the door pose, four from 20 cm lower, as the sim machine's model is built).
TEST(MachineModel, CarvingDropsTheMixedPixelsUnderTheLipAndKeepsThePanel) {
  std::vector<machine::Capture> captures;
  std::vector<Eigen::Vector3f> fused;
  for (std::uint64_t seed = 3000; seed < 3012; ++seed) {
    sim::SceneSpec spec;
    spec.kind = sim::SceneKind::drum_empty;
    spec.seed = seed;
    sim::Truth view = *sim::cached_scene(spec);
    if (seed >= 3008) view.X_WC = sim::lowered_camera(view, 0.2);
    machine::Capture c{render(view, seed), view.machine->X_WM.inverse() * view.X_WC};
    for (std::size_t i = 0; i < c.cloud.size(); ++i)
      if (c.cloud.valid(i)) fused.push_back((c.X_MC * c.cloud.points[i].cast<double>()).cast<float>());
    captures.push_back(std::move(c));
  }
  const auto points = machine::voxel_downsample(fused, 0.004);
  const auto votes = machine::seen_through(points, captures, 0.01);
  ASSERT_EQ(votes.size(), points.size());
  // M: y out of the front, z up, the opening centre at the origin.
  std::size_t skirt = 0, skirt_kept = 0, panel = 0, panel_carved = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector3f& p = points[k];
    if (std::abs(p.x()) < 0.1f && p.z() < -0.175f && p.z() > -0.25f && p.y() > 0.015f) ++skirt, skirt_kept += votes[k] == 0;
    if (std::abs(p.y()) < 0.003f && std::hypot(p.x(), p.z()) > 0.2f) ++panel, panel_carved += votes[k] > 0;
  }
  std::printf("fused %zu points: skirt under the lip %zu, %zu kept; panel %zu, %zu carved\n", points.size(), skirt, skirt_kept, panel,
              panel_carved);
  EXPECT_GE(skirt, 30u) << "the captures' mixed pixels: the case the carving is for";
  EXPECT_LE(skirt_kept * 10, skirt) << "at least 90% of the skirt carved";
  EXPECT_GT(panel, 5000u);
  EXPECT_LE(panel_carved * 1000, panel) << "at most 0.1% of the panel's own points carved";
  // An unorganised capture cannot say what its rays saw.
  machine::Capture flat{captures.front().cloud, captures.front().X_MC};
  flat.cloud.width = static_cast<std::uint32_t>(flat.cloud.size());
  flat.cloud.height = 1;
  EXPECT_THROW(machine::seen_through(points, {flat}, 0.01), InputError);
}

// Empty machines from the varied observation pose (+-10 cm, +-15 deg): the registration from a
// cold start, from a warm start (the previous frame 2 cm / 3 deg away) and from the robot's pose
// with a 5 mm / 1 deg hand-eye error, and the difference map, which must find nothing.
TEST(DrumRegistration, EmptyMachinesRegisterAndNothingDiffers) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  const auto model = sim_model();
  machine::Registrar reg(model, registration_params());
  const int n = env_count("CREASE_RECOVERY_EMPTY", 8);
  Tally cold, warm, known;
  int nothing = 0;
  for (int k = 0; k < n; ++k) {
    sim::SceneSpec spec;
    spec.kind = sim::SceneKind::drum_empty;
    spec.seed = 2000 + static_cast<std::uint64_t>(k);  // the model was built from seeds 1000-1007
    const auto t = sim::cached_scene(spec);
    const Cloud c = render(*t, spec.seed);
    const Eigen::Isometry3d truth = truth_X_CM(*t);
    auto t0 = std::chrono::steady_clock::now();
    const auto rc = reg.cold(c);
    cold.add(model, rc, truth, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    t0 = std::chrono::steady_clock::now();
    const auto rw = reg.refine_or_cold(c, perturb(truth, 0.02, 3.0, k), "warm");
    warm.add(model, rw, truth, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    t0 = std::chrono::steady_clock::now();
    const auto rk = reg.refine_or_cold(c, perturb(truth, 0.005, 1.0, k + 100), "known_pose");
    known.add(model, rk, truth, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (rk.ok) {
      const auto count = reg.difference(c, rk.X_CM, machine::DifferenceParams{}).misplaced_count;
      nothing += count < 80;
      if (std::getenv("CREASE_TEST_VERBOSE") && count >= 80) std::cout << "  " << spec.id() << ": " << count << " misplaced points in an empty machine\n";
    }
  }
  std::cout << "cold:       " << cold.str() << "\nwarm:       " << warm.str() << "\nknown pose: " << known.str()
            << "\nnothing to recover: " << nothing << "/" << n << "\n";
  // Cold: never a wrong registration accepted; right in 95% (30/30 measured on seeds 2000-2029
  // with the template fallback; 28/30 without it, the misses refused: views that show too little
  // beyond the opening).
  EXPECT_EQ(cold.accepted_wrong, 0) << cold.str();
  EXPECT_GE(cold.within, static_cast<int>(std::ceil(0.95 * n - 1e-9)) - (n < 20 ? 1 : 0)) << cold.str();
  EXPECT_EQ(warm.accepted_wrong + known.accepted_wrong, 0);
  EXPECT_GE(warm.within, static_cast<int>(std::ceil(0.95 * n - 1e-9))) << warm.str();
  EXPECT_GE(known.within, static_cast<int>(std::ceil(0.95 * n - 1e-9))) << known.str();
  EXPECT_GE(nothing, static_cast<int>(std::ceil(0.95 * n - 1e-9)));
}

namespace {
// An empty machine seen 40 deg down from half a metre in front of the door: the panel, the door
// ring's lower lip and the floor, no rim with the drum behind it.
sim::SceneSpec pitched_spec() {
  sim::SceneSpec spec;
  spec.kind = sim::SceneKind::drum_empty;
  spec.seed = 2101;
  return spec;
}
sim::Truth pitched_down_view(const sim::SceneSpec& spec) {
  sim::Truth t = *sim::cached_scene(spec);
  const auto& m = *t.machine;
  const Eigen::Vector3d eye = m.opening_centre_W + 0.50 * m.front_normal_W + Eigen::Vector3d(0.04, 0, 0.05);
  const Eigen::Vector3d target = m.opening_centre_W + Eigen::Vector3d(0, 0, -0.40);
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d y = (-Eigen::Vector3d::UnitZ() - z * z.dot(-Eigen::Vector3d::UnitZ())).normalized();  // image down = world down
  t.X_WC.linear() << y.cross(z), y, z;
  t.X_WC.translation() = eye;
  return t;
}
}  // namespace

// A view pitched 40 deg down from half a metre in front of the door shows the panel, the door
// ring's lower lip and the floor, but no rim with the drum behind it: the door opening's circle
// cannot be found there. The template match (the front's height classes over every roll and
// shift) registers it; without that fallback the cold start must refuse, never guess.
TEST(DrumRegistration, APitchedDownViewWithoutTheOpeningRegistersByTheTemplate) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  const auto model = sim_model();
  const sim::SceneSpec spec = pitched_spec();
  const sim::Truth t = pitched_down_view(spec);
  const auto& m = *t.machine;
  const Cloud c = render(t, spec.seed);
  const Eigen::Isometry3d truth = truth_X_CM(t);
  machine::RegistrationParams opening_only;
  opening_only.template_fallback = false;
  machine::Registrar without(model, opening_only);
  const auto r0 = without.cold(c);
  const auto [dt0, dr0] = machine::pose_error(model, r0.X_CM, truth);
  std::cout << "opening only: ok " << r0.ok << ", " << dt0 * 1000 << " mm, " << dr0 * 180 / M_PI << " deg: " << r0.reason << "\n";
  EXPECT_FALSE(r0.ok && (dt0 > 0.005 || dr0 > M_PI / 180)) << "a wrong registration was accepted";
  EXPECT_FALSE(r0.ok) << "the opening was found after all: this view no longer tests the template match";
  machine::Registrar with(model, machine::RegistrationParams{});
  {
    const auto rt = with.refine(c, truth, "known_pose");
    const auto [a, b] = machine::pose_error(model, rt.X_CM, truth);
    std::cout << "ICP from the truth: ok " << rt.ok << ", " << a * 1000 << " mm, " << b * 180 / M_PI << " deg, fitness " << rt.fitness << ", rmse " << rt.rmse_m << "\n";
  }
  const auto r1 = with.cold(c);
  const auto [dt1, dr1] = machine::pose_error(model, r1.X_CM, truth);
  std::cout << "with the template: ok " << r1.ok << ", " << dt1 * 1000 << " mm, " << dr1 * 180 / M_PI << " deg, fitness " << r1.fitness << ", rmse " << r1.rmse_m << ", " << r1.global_ms
            << " ms global step " << r1.reason << "\n";
  EXPECT_TRUE(r1.ok) << r1.reason;
  EXPECT_LT(dt1, 0.005);
  EXPECT_LT(dr1, M_PI / 180);
  machine::RegistrationParams template_only;
  template_only.global_method = "plane_template";
  machine::Registrar only(model, template_only);
  const auto r2 = only.cold(c);
  const auto [dt2, dr2] = machine::pose_error(model, r2.X_CM, truth);
  EXPECT_TRUE(r2.ok && dt2 < 0.005 && dr2 < M_PI / 180) << "plane_template: " << dt2 * 1000 << " mm, " << dr2 * 180 / M_PI << " deg " << r2.reason;
}

// A view of flat panel and floor alone fixes no slide along them: ICP from a start 8 mm off along
// the panel stays wherever it lands, and the registration must be refused, not accepted off. The
// same view with the door ring in it is accepted. (Known answer: the ring's points are cut from
// the cloud by the truth.)
TEST(DrumRegistration, AViewOfFlatPanelAndFloorIsRefusedForItsSlide) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  const auto model = sim_model();
  const sim::SceneSpec spec = pitched_spec();
  const sim::Truth t = pitched_down_view(spec);
  const auto& m = *t.machine;
  const Cloud full = render(t, spec.seed);
  Cloud flat = full;
  int kept = 0;
  for (std::size_t i = 0; i < flat.points.size(); ++i) {
    if (!flat.valid(i)) continue;
    const Eigen::Vector3d w = t.X_WC * flat.points[i].cast<double>();
    const Eigen::Vector3d d = w - m.opening_centre_W;
    const double radial = (d - d.dot(m.front_normal_W) * m.front_normal_W).norm();
    // Off: the ring and everything within 6 cm of it, and the panel's side edges.
    if (radial < m.opening_radius_m + 0.075 || std::abs(d.x()) > 0.25) flat.points[i] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
    else ++kept;
  }
  ASSERT_GT(kept, 3000) << "too little of the view is left to test";
  const Eigen::Isometry3d truth = truth_X_CM(t);
  Eigen::Isometry3d start = truth;
  start.translate(Eigen::Vector3d(0.008, 0, 0));  // 8 mm along the panel, in the machine frame
  machine::Registrar reg(model, machine::RegistrationParams{});
  const auto on_full = reg.refine(full, start, "known_pose");
  const auto on_flat = reg.refine(flat, start, "known_pose");
  const auto [dt_full, dr_full] = machine::pose_error(model, on_full.X_CM, truth);
  const auto [dt_flat, dr_flat] = machine::pose_error(model, on_flat.X_CM, truth);
  std::cout << "with the ring: ok " << on_full.ok << ", " << dt_full * 1000 << " mm, slide " << on_full.slide_constraint << "\n"
            << "panel and floor: ok " << on_flat.ok << ", " << dt_flat * 1000 << " mm, slide " << on_flat.slide_constraint << ", fitness " << on_flat.fitness
            << ": " << on_flat.reason << "\n";
  EXPECT_TRUE(on_full.ok && dt_full < 0.005 && dr_full < M_PI / 180) << on_full.reason;
  EXPECT_LT(on_flat.slide_constraint, on_full.slide_constraint);
  EXPECT_FALSE(on_flat.ok) << "a view that cannot fix the slide was accepted, " << dt_flat * 1000 << " mm off";
  EXPECT_NE(on_flat.reason.find("does not fix"), std::string::npos) << on_flat.reason;
}

// A view pitched steeply down onto the floor from half a metre in front of the door: the panel,
// the door ring's lower lip at the image's top edge, and the floor.
sim::Truth steep_view(int seed, double target_below) {
  sim::SceneSpec spec;
  spec.kind = sim::SceneKind::drum_empty;
  spec.seed = static_cast<std::uint64_t>(seed);
  sim::Truth t = *sim::cached_scene(spec);
  const auto& m = *t.machine;
  const Eigen::Vector3d eye = m.opening_centre_W + 0.50 * m.front_normal_W;
  const Eigen::Vector3d target = m.opening_centre_W - Eigen::Vector3d(0, 0, target_below);
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d y = (-Eigen::Vector3d::UnitZ() - z * z.dot(-Eigen::Vector3d::UnitZ())).normalized();
  t.X_WC.linear() << y.cross(z), y, z;
  t.X_WC.translation() = eye;
  return t;
}

// Known answers on two steep views of an empty machine (seed 2104):
// - looking 0.55 m below the opening, the fit is refused for its slide along panel and floor, but
//   it is a few millimetres off: the camera turned toward its door opening sees the opening and
//   the ring, and the cold start registers that view within 5 mm and 1 deg;
// - looking 0.65 m below, the view also fits the machine upside down (its top, the panel and the
//   upper lip, 180 deg off): accepted 637 mm off before the upright check. With the camera's
//   orientation on the cloud that fit is refused, and the best refused one is the right one.
TEST(DrumRegistration, ARefusedViewTurnedTowardTheOpeningRegisters) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  const auto model = sim_model();
  machine::Registrar reg(model, machine::RegistrationParams{});
  {
    const sim::Truth t = steep_view(2104, 0.55);
    const auto r = reg.cold(render(t, 2104));
    const auto [dt, dr] = machine::pose_error(model, r.X_CM, truth_X_CM(t));
    std::cout << "steep view: ok " << r.ok << ", " << dt * 1000 << " mm, slide " << r.slide_constraint << ": " << r.reason << "\n";
    ASSERT_FALSE(r.ok) << "this view is registered from the start: it no longer tests looking again";
    EXPECT_LT(dt, 0.01) << "the best refused fit is far off: its opening would send the camera astray";
    const auto look = machine::look_toward_opening(model, r, 30 * M_PI / 180);
    ASSERT_TRUE(look);
    EXPECT_LE(look->turn_rad, 30 * M_PI / 180 + 1e-9);
    EXPECT_LT(look->X_SN.linear().col(2).y(), -std::sin(10 * M_PI / 180)) << "the camera should turn up, toward the opening";
    sim::Truth moved = t;
    moved.X_WC = t.X_WC * look->X_SN;
    const auto r2 = reg.cold(render(moved, 2105));
    const auto [dt2, dr2] = machine::pose_error(model, r2.X_CM, truth_X_CM(moved));
    std::cout << "turned " << look->turn_rad * 180 / M_PI << " deg: ok " << r2.ok << ", " << dt2 * 1000 << " mm, " << dr2 * 180 / M_PI << " deg\n";
    EXPECT_TRUE(r2.ok) << r2.reason;
    EXPECT_LT(dt2, 0.005);
    EXPECT_LT(dr2, M_PI / 180);
    EXPECT_FALSE(machine::look_toward_opening(model, r2, 30 * M_PI / 180)) << "an accepted registration asks for no look";
  }
  {
    const sim::Truth t = steep_view(2104, 0.65);
    Cloud c = render(t, 2104);
    c.X_WS = t.X_WC;
    const auto r = reg.cold(c);
    const auto [dt, dr] = machine::pose_error(model, r.X_CM, truth_X_CM(t));
    std::cout << "steeper view, up known: ok " << r.ok << ", " << dt * 1000 << " mm, " << dr * 180 / M_PI << " deg: " << r.reason << "\n";
    EXPECT_FALSE(r.ok && (dt > 0.005 || dr > M_PI / 180)) << "a wrong registration was accepted";
    EXPECT_LT(dr, 2 * M_PI / 180) << "the best fit stands off upright";
    EXPECT_TRUE(r.upright);
    EXPECT_TRUE(r.ok || machine::look_toward_opening(model, r, 30 * M_PI / 180)) << "refused without a way to look again";
  }
}

// A registration from a far-off start must not be accepted as if it were right: it either
// ends accepted near the truth (the global step rescued it) or is refused.
TEST(DrumRegistration, WrongStartIsRescuedOrRefused) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  const auto model = sim_model();
  machine::Registrar reg(model, registration_params());
  sim::SceneSpec spec;
  spec.kind = sim::SceneKind::drum_empty;
  spec.seed = 2100;
  const auto t = sim::cached_scene(spec);
  const Cloud c = render(*t, spec.seed);
  const Eigen::Isometry3d truth = truth_X_CM(*t);
  const auto r = reg.refine(c, perturb(truth, 0.25, 40.0, 3), "warm");
  const auto [dt, dr] = machine::pose_error(model, r.X_CM, truth);
  EXPECT_TRUE(!r.ok || (dt < 0.01 && dr < 2 * M_PI / 180)) << "accepted a wrong pose: " << dt * 1000 << " mm, " << dr * 180 / M_PI << " deg";
  const auto rf = reg.refine_or_cold(c, perturb(truth, 0.25, 40.0, 3), "warm");
  const auto [dt2, dr2] = machine::pose_error(model, rf.X_CM, truth);
  EXPECT_TRUE(rf.ok);
  EXPECT_LT(dt2, 0.005);
  EXPECT_LT(dr2, M_PI / 180);
}

// A cloth hanging out of the door: the difference map finds it, and only it: 90% of the
// misplaced points lie within 1 cm of a true cloth node outside the drum.
TEST(DrumRegistration, HangingClothIsTheDifference) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  const auto model = sim_model();
  machine::Registrar reg(model, registration_params());
  const int n = env_count("CREASE_RECOVERY_HANGING", 2);
  int found = 0, clean = 0;
  for (int k = 0; k < n; ++k) {
    sim::SceneSpec spec;
    spec.kind = sim::SceneKind::drum;
    spec.cloths = {"small_towel"};
    spec.seed = 3000 + static_cast<std::uint64_t>(k);
    const auto t = sim::cached_scene(spec);
    const Cloud c = render(*t, spec.seed);
    const auto r = reg.refine_or_cold(c, perturb(truth_X_CM(*t), 0.005, 1.0, k), "known_pose");
    ASSERT_TRUE(r.ok) << r.reason;
    const auto d = reg.difference(c, r.X_CM, machine::DifferenceParams{});
    std::vector<Eigen::Vector3d> outside;  // true cloth nodes in front of the panel, camera frame
    for (const auto& p : t->cloth_nodes[0])
      if ((p - t->machine->opening_centre_W).dot(t->machine->front_normal_W) > 0.0) outside.push_back(t->X_WC.inverse() * p);
    int near = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!d.misplaced[i]) continue;
      double best = 1e9;
      for (const auto& q : outside) best = std::min(best, (q - c.points[i].cast<double>()).norm());
      near += best < 0.01;
    }
    std::cout << spec.id() << ": " << d.misplaced_count << " misplaced points, " << near << " within 1 cm of the cloth outside the drum ("
              << outside.size() << " nodes outside)\n";
    found += d.misplaced_count >= 80 || outside.size() < 20;
    // 90%, not all: 35% of the pixels on a depth edge are flying pixels, mixed between the cloth and what lies behind.
    clean += d.misplaced_count == 0 || near >= 0.9 * static_cast<double>(d.misplaced_count);
  }
  EXPECT_EQ(found, n);
  EXPECT_EQ(clean, n);
}

// Figures on a folder of saved `crease sim --scene drum` scenes (CREASE_RECOVERY_DATASET=DIR):
// the registration from the three starts against the truth, and whether the difference map
// keeps to the cloth that hangs out. Without the variable it says so and skips.
TEST(DrumRegistration, DatasetFigures) {
  const char* dir = std::getenv("CREASE_RECOVERY_DATASET");
  if (!dir) GTEST_SKIP() << "set CREASE_RECOVERY_DATASET to a folder of `crease sim --scene drum` scenes for these figures";
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  const auto model = sim_model();
  machine::Registrar reg(model, registration_params());
  std::vector<fs::path> scenes;
  for (const auto& e : fs::directory_iterator(dir))
    if (fs::exists(e.path() / "truth.json")) scenes.push_back(e.path());
  std::sort(scenes.begin(), scenes.end());
  ASSERT_FALSE(scenes.empty()) << dir << " holds no scene folder";
  Tally cold, looking, looking_up, warm, known;
  int clean = 0, k = 0;
  for (const auto& s : scenes) {
    const sim::Truth t = sim::load_truth(s.string());
    const Cloud c = io::read_cloud((s / "cloud.pcd").string());
    const Eigen::Isometry3d truth = truth_X_CM(t);
    auto timed = [&](Tally& tally, auto&& f) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = f();
      tally.add(model, r, truth, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      return r;
    };
    const double cold_ms_before = cold.ms;
    const auto rc = timed(cold, [&] { return reg.cold(c); });
    // Cold, with the camera free to move: a refused view is rendered again from the camera
    // turned toward the best refused fit's door opening (as the PicoFlexx source does), up to
    // Pipeline::kMaxLooks times, and judged against the truth of the last view. `with_up`: the
    // clouds carry the camera's orientation (a robot's FK), so fits that stand off upright are
    // refused (RegistrationParams::max_up_error_rad); the start is still cold.
    auto cold_looking = [&](Tally& tally, bool with_up, const machine::RegistrationResult& first, double first_ms) {
      sim::Truth view = t;
      machine::RegistrationResult r = first;
      double ms = first_ms;  // every view's registration (not the rendering)
      for (int look = 1; look <= Pipeline::kMaxLooks && !r.ok; ++look) {
        const auto turn = machine::look_toward_opening(model, r, 30.0 * M_PI / 180.0);
        if (!turn) break;
        tally.looked += look == 1;
        view.X_WC = view.X_WC * turn->X_SN;
        Cloud moved = render(view, t.spec.seed + static_cast<std::uint64_t>(look));
        if (with_up) moved.X_WS = view.X_WC;
        const auto t0 = std::chrono::steady_clock::now();
        r = reg.cold(moved);
        ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        if (std::getenv("CREASE_TEST_VERBOSE")) std::cout << "  look " << look << ", turned " << turn->turn_rad * 180 / M_PI << " deg:\n";
      }
      tally.add(model, r, truth_X_CM(view), ms);
    };
    cold_looking(looking, false, rc, cold.ms - cold_ms_before);
    {
      Cloud up = c;
      up.X_WS = t.X_WC;
      const auto t0 = std::chrono::steady_clock::now();
      const auto ru = reg.cold(up);
      cold_looking(looking_up, true, ru, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    timed(warm, [&] { return reg.refine_or_cold(c, perturb(truth, 0.02, 3.0, k), "warm"); });
    const auto rk = timed(known, [&] { return reg.refine_or_cold(c, perturb(truth, 0.005, 1.0, k + 100), "known_pose"); });
    ++k;
    if (!rk.ok) continue;
    const auto d = reg.difference(c, rk.X_CM, machine::DifferenceParams{});
    int near = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!d.misplaced[i]) continue;
      double best = 1e9;
      for (const auto& p : t.cloth_nodes[0])
        if ((p - t.machine->opening_centre_W).dot(t.machine->front_normal_W) > 0.0) best = std::min(best, (t.X_WC.inverse() * p - c.points[i].cast<double>()).norm());
      near += best < 0.01;
    }
    clean += d.misplaced_count == 0 || near >= 0.9 * static_cast<double>(d.misplaced_count);
  }
  const int n = static_cast<int>(scenes.size());
  std::cout << n << " scenes\ncold:       " << cold.str() << "\ncold, looking again (" << looking.looked << " looked): " << looking.str()
            << "\ncold, up known, looking again (" << looking_up.looked << " looked): " << looking_up.str()
            << "\nwarm:       " << warm.str() << "\nknown pose: " << known.str()
            << "\ndifference map on the cloth outside the drum (90% of its points within 1 cm): " << clean << "/" << n << "\n";
  // The issue's bar, 95% within 5 mm and 1 deg, for every start (cold: 71/73 on the loops' 73
  // scenes with the template fallback, 51/73 without; the two misses accepted 5 and 6 mm off, on
  // views that show only the lower lip, where the fit is flat along the panel).
  // A cold start on one view: 81/90 on three unseen sets of 30 (session 14, docs/05); with the
  // camera free to turn toward the best refused fit's opening, 85/90; and with the camera's
  // orientation on the cloud, as every robot frame has it, 89/90. The bar is the pipelines'
  // configuration.
  EXPECT_GE(looking_up.within, static_cast<int>(std::ceil(0.95 * n - 1e-9))) << looking_up.str();
  EXPECT_EQ(cold.accepted_wrong + looking.accepted_wrong + looking_up.accepted_wrong, 0) << "a wrong cold registration was accepted";
  EXPECT_EQ(warm.accepted_wrong + known.accepted_wrong, 0) << "a wrong registration was accepted";
  EXPECT_GE(known.within, static_cast<int>(std::ceil(0.95 * n - 1e-9)));
  EXPECT_GE(warm.within, static_cast<int>(std::ceil(0.95 * n - 1e-9)));
  EXPECT_GE(clean, static_cast<int>(std::ceil(0.9 * n - 1e-9)));
}

// The recovery descriptors end to end, through the real registry and plugins, on a saved
// simulated scene (seed 4027): the paper's selector takes the candidate farthest from the
// perceived drum centre, the baseline the misplaced point nearest the camera; both targets lie on
// the cloth outside the drum, and result.json carries the registration and the drum centre.
TEST(RecoveryPipeline, SelectorsAndResultOnASimulatedScene) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  sim::SceneSpec spec;
  spec.kind = sim::SceneKind::drum;
  spec.cloths = {"small_towel"};
  spec.seed = 4027;
  const auto world = sim::World::generate(spec);
  const sim::Truth& t = world->truth();
  const fs::path dir = fs::temp_directory_path() / ("crease_recovery_scene_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<sim::Mesh> statics;
  for (const auto& m : world->meshes())
    if (m.name.rfind("cloth_", 0) != 0) statics.push_back(m);
  sim::save_truth(dir.string(), t, statics);
  io::write_pcd((dir / "cloud.pcd").string(), render(t, spec.seed), true);
  std::vector<Eigen::Vector3d> outside_C;
  for (const auto& p : t.cloth_nodes[0])
    if ((p - t.machine->opening_centre_W).dot(t.machine->front_normal_W) > 0.0) outside_C.push_back(t.X_WC.inverse() * p);
  auto on_cloth = [&](const Eigen::Vector3d& g) {
    double best = 1e9;
    for (const auto& q : outside_C) best = std::min(best, (q - g).norm());
    return best;
  };
  Registry registry({CREASE_PLUGIN_DIR});
  LoadOptions lo;
  lo.input_override = dir.string();
  for (const std::string name : {"wm_recovery.yaml", "baselines/nearest_to_camera.yaml"}) {
    auto spec_p = load_pipeline(std::string(CREASE_SOURCE_DIR) + "/pipelines/" + name, registry, lo);
    Pipeline p(spec_p);
    Frame f;
    ASSERT_TRUE(p.next(f));
    ASSERT_TRUE(f.get<Cloud>(spec_p.source.id + ".cloud").X_WS.has_value()) << "the dataset's camera pose was not attached";
    p.process(f, "");
    ASSERT_EQ(f.status, "ok") << name << ": " << f.reason;
    const auto& g = f.get<GraspPose>("select.grasp");
    EXPECT_LT(on_cloth(g.position), 0.015) << name << ": target off the hanging cloth";
    const auto j = frame_result_json(f, spec_p);
    ASSERT_TRUE(j.contains("registration")) << name;
    EXPECT_EQ(j["registration"]["mode"], "known_pose");
    ASSERT_TRUE(j.contains("drum_centre"));
    const Eigen::Vector3d dc(j["drum_centre"][0].get<double>(), j["drum_centre"][1].get<double>(), j["drum_centre"][2].get<double>());
    EXPECT_LT((dc - t.X_WC.inverse() * t.machine->drum_centre_W).norm(), 0.01) << name << ": perceived drum centre";
    if (name == "wm_recovery.yaml") {
      const Eigen::Vector3d c = f.get<Transform>("segment.drum").origin();
      for (const auto& cand : f.get<PoseList>("poses.poses").poses)
        EXPECT_LE((cand.position - c).norm(), (g.position - c).norm() + 1e-9) << "a candidate lies farther from the drum centre";
      // The ranking a planner falls back along: the chosen grasp first, then farther to nearer,
      // the candidates whose open jaws land on the door ring after the others (the ring check).
      const auto& ranked = f.get<PoseList>("select.ranked").poses;
      ASSERT_FALSE(ranked.empty());
      EXPECT_LT((ranked.front().position - g.position).norm(), 1e-12);
      const auto ring = selectors::door_ring(f.get<Polygon>("segment.opening"), f.get<Plane>("segment.plane").normal);
      auto on_ring = [&](const GraspPose& p) { return selectors::lands_on_ring(ring, p, selectors::RingParams()); };
      for (std::size_t i = 1; i < ranked.size(); ++i) {
        EXPECT_LE(on_ring(ranked[i - 1]), on_ring(ranked[i])) << "rank " << i << ": on the ring before one clear of it";
        if (on_ring(ranked[i - 1]) == on_ring(ranked[i]))
          EXPECT_GE((ranked[i - 1].position - c).norm(), (ranked[i].position - c).norm() - 1e-12) << "rank " << i << " out of order";
      }
      EXPECT_LE(ranked.size(), f.get<PoseList>("poses.poses").poses.size());
    } else {
      const Cloud& c = f.get<Cloud>(spec_p.source.id + ".cloud");
      const auto& mask = f.get<PointMask>("segment.cloth").values;
      double nearest = 1e9;
      for (std::size_t i = 0; i < c.size(); ++i)
        if (mask[i]) nearest = std::min(nearest, static_cast<double>(c.points[i].norm()));
      EXPECT_NEAR(g.position.norm(), nearest, 1e-5) << "the baseline did not take the misplaced point nearest the camera";
    }
  }
  fs::remove_all(dir);
}

namespace {
// The camera level with the upper half of the door, half a metre in front: the front below the
// opening, where a cloth over the lip hangs, is out of view (40 deg below the optical axis; the
// PicoFlexx sees 22 deg down).
sim::Truth looking_too_high(sim::Truth t) {
  const auto& m = *t.machine;
  const Eigen::Vector3d eye = m.opening_centre_W + 0.50 * m.front_normal_W + Eigen::Vector3d(0.02, 0, 0.12);
  const Eigen::Vector3d z = -m.front_normal_W;
  const Eigen::Vector3d y = -Eigen::Vector3d::UnitZ();
  t.X_WC.linear() << y.cross(z), y, z;
  t.X_WC.translation() = eye;
  return t;
}
fs::path save_scene(const sim::Truth& t, const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("crease_look_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  sim::save_truth(dir.string(), t, {});
  io::write_pcd((dir / "cloud.pcd").string(), render(t, t.spec.seed), true);
  return dir;
}
// One frame of pipelines/wm_recovery.yaml on a saved scene: read by the file source (a camera
// that cannot move) or replayed by the simulated PicoFlexx (which renders a look again).
Frame run_recovery(Registry& registry, const fs::path& dir, bool movable) {
  LoadOptions lo;
  if (movable) lo.source_params["replay"] = dir.string();
  else lo.input_override = dir.string();
  auto spec = load_pipeline(std::string(CREASE_SOURCE_DIR) + "/pipelines/wm_recovery.yaml", registry, lo);
  Pipeline p(spec);
  Frame f;
  EXPECT_TRUE(p.next(f));
  p.process(f, "");
  return f;
}
}  // namespace

// "Nothing differs" is only true of what the camera saw. A view that does not show the front
// below the door opening ends `look_again`, pitched down; the simulated PicoFlexx then renders
// the scene from there. Known answers: an empty machine ends nothing_to_recover from the lower
// view; a hanging cloth out of the first view is found in the second and the target lies on it.
// A file cannot be looked at again: it keeps `look_again`, never `nothing_to_recover`.
TEST(RecoveryPipeline, AViewThatMissesTheFrontBelowTheDoorLooksAgainLower) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  Registry registry({CREASE_PLUGIN_DIR});
  auto run = [&](const fs::path& dir, bool movable) { return run_recovery(registry, dir, movable); };
  sim::SceneSpec empty_spec;
  empty_spec.kind = sim::SceneKind::drum_empty;
  empty_spec.seed = 2103;
  const fs::path empty_dir = save_scene(looking_too_high(*sim::cached_scene(empty_spec)), "empty");
  {
    const Frame fixed = run(empty_dir, false);
    EXPECT_EQ(fixed.status, "look_again") << fixed.reason;
    EXPECT_NE(fixed.reason.find("below the door opening is in view"), std::string::npos) << fixed.reason;
    ASSERT_TRUE(fixed.look_request);
    const Eigen::Vector3d new_z = fixed.look_request->linear().col(2);
    EXPECT_GT(new_z.y(), std::sin(10 * M_PI / 180)) << "the camera should pitch down (image y), by 10-30 deg";
    const Frame moved = run(empty_dir, true);
    EXPECT_EQ(moved.status, "nothing_to_recover") << moved.reason;
    EXPECT_EQ(moved.looks, 1);
    const auto& rep = moved.get<Report>("segment.registration");
    std::string mode;
    for (const auto& [k, v] : rep.texts) if (k == "mode") mode = v;
    EXPECT_EQ(mode, "known_pose");
    ASSERT_TRUE(rep.number("watch_coverage"));
    EXPECT_GE(*rep.number("watch_coverage"), 0.9) << "the lower view shows the front below the door";
  }
  sim::SceneSpec spec;
  spec.kind = sim::SceneKind::drum;
  spec.cloths = {"small_towel"};
  spec.seed = 4027;
  const sim::Truth hanging = looking_too_high(*sim::cached_scene(spec));
  const fs::path dir = save_scene(hanging, "hanging");
  const Frame fixed = run(dir, false);
  EXPECT_EQ(fixed.status, "look_again") << "the cloth is in the first view after all: " << fixed.reason;
  const Frame moved = run(dir, true);
  ASSERT_EQ(moved.status, "ok") << moved.reason;
  EXPECT_EQ(moved.looks, 1);
  // The target, in the camera frame of the view it was found in, lies on the cloth outside the drum.
  const Eigen::Isometry3d X_WN = hanging.X_WC * *fixed.look_request;
  double best = 1e9;
  const Eigen::Vector3d g = X_WN * moved.get<GraspPose>("select.grasp").position;
  for (const auto& q : hanging.cloth_nodes[0])
    if ((q - hanging.machine->opening_centre_W).dot(hanging.machine->front_normal_W) > 0.0) best = std::min(best, (q - g).norm());
  EXPECT_LT(best, 0.015) << "target off the hanging cloth";
  fs::remove_all(empty_dir);
  fs::remove_all(dir);
}


// The runtime's side of a refused registration (wm_recovery.yaml, start auto): the steep view of
// an empty machine is refused from the robot's pose and from the global step. From a file the
// frame ends registration_failed, and carries the turn it asked for; through the simulated
// PicoFlexx the camera turns toward the door opening, and the new view ends nothing_to_recover
// with the model within 5 mm and 1 deg of the truth of that view.
TEST(RecoveryPipeline, ARefusedRegistrationLooksTowardTheDoorOpening) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  Registry registry({CREASE_PLUGIN_DIR});
  const sim::Truth t = steep_view(2104, 0.55);
  const fs::path dir = save_scene(t, "refused");
  auto run = [&](bool movable) { return run_recovery(registry, dir, movable); };
  const Frame fixed = run(false);
  EXPECT_EQ(fixed.status, "registration_failed") << fixed.reason;
  EXPECT_NE(fixed.reason.find("toward the door opening"), std::string::npos) << fixed.reason;
  ASSERT_TRUE(fixed.look_request);
  EXPECT_EQ(fixed.looks, 0);
  const Frame moved = run(true);
  EXPECT_EQ(moved.status, "nothing_to_recover") << moved.reason;
  EXPECT_EQ(moved.looks, 1);
  ASSERT_TRUE(moved.has("segment.X_CM"));
  const Eigen::Isometry3d truth = (t.X_WC * *fixed.look_request).inverse() * t.machine->X_WM;
  const auto [dt, dr] = machine::pose_error(sim_model(), moved.get<Transform>("segment.X_CM").X, truth);
  EXPECT_LT(dt, 0.005);
  EXPECT_LT(dr, M_PI / 180);
  fs::remove_all(dir);
}

// An executed push after a look (pipelines/sim/wm_recovery_execute.yaml): the grasp is expressed
// in the camera of the view it was found in, so the arm first moves the camera there from the
// door observation pose, then plans the push from that camera. Known answers: at the end of the
// `look` segment the forward kinematics put the camera where the frame was taken (within 5 mm and
// 1 deg), and the jaw tips close at the grasp the perception chose (within 2 cm, camera frame).
// Before, the planner converted the grasp with the observation camera: 10-30 deg off.
TEST(RecoveryPipeline, AnExecutedPushAfterALookMovesTheCameraFirst) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  Registry registry({CREASE_PLUGIN_DIR});
  sim::SceneSpec spec;
  spec.kind = sim::SceneKind::drum;
  spec.cloths = {"small_towel"};
  spec.seed = 4027;
  const fs::path dir = save_scene(looking_too_high(*sim::cached_scene(spec)), "execute");
  LoadOptions lo;
  lo.source_params["replay"] = dir.string();
  auto ps = load_pipeline(std::string(CREASE_SOURCE_DIR) + "/pipelines/sim/wm_recovery_execute.yaml", registry, lo);
  Pipeline p(ps);
  Frame f;
  ASSERT_TRUE(p.next(f));
  p.process(f, "");
  ASSERT_EQ(f.looks, 1) << f.status << ": " << f.reason;
  ASSERT_TRUE(f.has("execute.execution")) << f.status << ": " << f.reason;
  const auto& rep = f.get<Report>("execute.execution");
  ASSERT_TRUE(rep.number("look_time_s")) << "no look segment in the executed trajectory";
  const auto& traj = f.get<JointTrajectory>("execute.trajectory");
  const Robot& robot = *p.hardware().robot;
  const robot::Vector q0 = robot.door_observation_joints();
  ASSERT_FALSE(traj.positions.empty());
  for (int i = 0; i < q0.size(); ++i) EXPECT_NEAR(traj.positions.front()[static_cast<std::size_t>(i)], q0[i], 1e-9);
  std::size_t k = 0;
  while (k + 1 < traj.times_s.size() && traj.times_s[k] < *rep.number("look_time_s") - 1e-9) ++k;
  robot::Vector q_look(q0.size());
  for (int i = 0; i < q0.size(); ++i) q_look[i] = traj.positions[k][static_cast<std::size_t>(i)];
  const Eigen::Isometry3d X_moved = robot.camera_in_base().inverse() * f.get<Transform>("robot.camera_pose").X;
  EXPECT_GT(Eigen::AngleAxisd(X_moved.linear()).angle(), 10 * M_PI / 180) << "the look did not turn the camera: nothing tested";
  const Eigen::Isometry3d want = robot.arm().forward(q0) * robot.hand_eye() * X_moved;
  const Eigen::Isometry3d got = robot.arm().forward(q_look) * robot.hand_eye();
  EXPECT_LT((want.translation() - got.translation()).norm(), 0.005);
  EXPECT_LT(Eigen::AngleAxisd(want.linear().transpose() * got.linear()).angle(), M_PI / 180);
  const auto& tips = f.get<PoseList>("execute.tip_path");
  ASSERT_FALSE(tips.poses.empty()) << "the jaws never closed: " << traj.reason;
  EXPECT_LT((tips.poses.front().position - f.get<GraspPose>("execute.grasp").position).norm(), 0.02)
      << "the jaws closed away from the grasp, in the camera frame of the view";
  fs::remove_all(dir);
}

namespace {
// A door step planned as `crease task` plans it on a loop scene (its view written to `cloud`, read
// through input_override), with the judge parameters `crease task` executes it with: the
// planner's jaw-tip path after closing, the press force and depth its execution report names.
struct DoorPlan {
  GraspPose pose_W;
  sim::JudgeParams params;
  double highest_tip_z = -1e9, last_tip_depth = 0;
  bool ok = false;
};
DoorPlan plan_door_step(const sim::Truth& truth, const fs::path& cloud, const std::string& descriptor) {
  Registry registry({CREASE_PLUGIN_DIR});
  LoadOptions lo;
  lo.input_override = cloud.string();
  const std::string path = fs::path(descriptor).is_absolute() ? descriptor : std::string(CREASE_SOURCE_DIR) + "/" + descriptor;
  auto ps = load_pipeline(path, registry, lo);
  Pipeline p(ps);
  Frame f;
  EXPECT_TRUE(p.next(f));
  p.process(f, "");
  DoorPlan out;
  EXPECT_EQ(f.status, "ok") << descriptor << ": " << f.reason;
  if (!f.has("execute.grasp") || !f.has("execute.tip_path") || f.get<PoseList>("execute.tip_path").poses.empty()) {
    ADD_FAILURE() << descriptor << ": no executed grasp";
    return out;
  }
  const auto& g = f.get<GraspPose>("execute.grasp");
  out.pose_W.position = truth.X_WC * g.position;
  out.pose_W.rotation = truth.X_WC.rotation() * g.rotation;
  for (const auto& q : f.get<PoseList>("execute.tip_path").poses) {
    const Eigen::Vector3d tip = truth.X_WC * q.position;
    out.params.tip_path_after_close.push_back(tip);
    out.highest_tip_z = std::max(out.highest_tip_z, tip.z());
  }
  out.params.path_dt_s = 0.01;
  const auto& report = f.get<Report>("execute.execution");
  if (const double* force = report.number("press_force_N")) out.params.descent_force_limit_N = *force;
  if (const double* depth = report.number("depth_below_target_m")) out.params.depth_below_target_m = *depth;
  const auto& m = *truth.machine;
  out.last_tip_depth = (m.opening_centre_W - out.params.tip_path_after_close.back()).dot(m.front_normal_W);
  out.ok = true;
  return out;
}
// Two door steps planned on one view of `truth` (rendered with the loop's noise seed).
std::pair<DoorPlan, DoorPlan> plan_two_door_steps(const sim::Truth& truth, std::uint64_t noise_seed, const std::string& first,
                                                  const std::string& second) {
  const fs::path dir = fs::temp_directory_path() / ("crease_door_view_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  io::write_pcd((dir / "cloud.pcd").string(), render(truth, noise_seed), true);
  auto plans = std::make_pair(plan_door_step(truth, dir / "cloud.pcd", first), plan_door_step(truth, dir / "cloud.pcd", second));
  fs::remove_all(dir);
  return plans;
}
}  // namespace

// The door step's push over the lower lip (pipelines/tasks/variants/recover_press_low.yaml, the
// press and `push_below_axis: 0.10`) against the push via the axis (variants/
// recover_nearest_fallback.yaml, crease's door step before session 24: press_low's fallback), on a
// scene the loading loop left (tests/fixtures/scenes/shirt_flap_over_lip: seed 344, step 7: the jeans in
// the drum, the shirt 92% inside and a flap of it over the lower lip of the door ring; recorded in
// session 18, before the world kept cloth out of the machine: 15 of the shirt's nodes lay inside
// the panel, and the first step puts them back out in front of it). Known answers: the push via
// the axis lifts the hold to the drum axis in front of the door before it goes in;
// `push_below_axis: 0.10` keeps the jaw tips at least 7 cm under the axis all the way (5 cm over
// the lip) and still ends inside the drum; executed in the scene as `crease task` executes it (the
// planner's tip path, the jaws opening before the hand withdraws), the flap goes in and nothing of
// the shirt is left outside. (The light touch's push over the lip, recover_low.yaml, pinches the
// flap edge-on here and it slips.)
TEST(RecoveryPipeline, APushOverTheLowerLipStaysUnderTheAxisAndTakesTheFlapIn) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  const sim::Truth truth = sim::load_truth(std::string(CREASE_SOURCE_DIR) + "/tests/fixtures/scenes/shirt_flap_over_lip");
  ASSERT_TRUE(truth.machine);
  const auto& m = *truth.machine;
  // The loop's own view of it (seed 344, the second door view: noise seed 344 * 1000 + 500 + 2).
  // The flap is small: 109 points of this view differ from the machine model, the door step's
  // threshold is 100, so another noise draw may see nothing out of place.
  const auto [via_axis, over_lip] =
      plan_two_door_steps(truth, 344502, "pipelines/tasks/variants/recover_nearest_fallback.yaml", "pipelines/tasks/variants/recover_press_low.yaml");
  ASSERT_TRUE(via_axis.ok && over_lip.ok);
  const double axis_z = m.opening_centre_W.z();
  EXPECT_NEAR((via_axis.pose_W.position - over_lip.pose_W.position).norm(), 0.0, 1e-9) << "the same grasp, another push";
  EXPECT_GT(via_axis.highest_tip_z, axis_z - 0.02) << "the push via the axis goes up to it";
  EXPECT_LT(over_lip.highest_tip_z, axis_z - 0.07);
  EXPECT_GT(over_lip.highest_tip_z, axis_z - m.opening_radius_m + 0.02) << "clear of the lower lip";
  EXPECT_GT(via_axis.last_tip_depth, m.panel_thickness_m + 0.05);
  EXPECT_GT(over_lip.last_tip_depth, m.panel_thickness_m + 0.05) << "the push ends inside the drum";
  const auto o = sim::judge_grasp(truth, over_lip.pose_W, over_lip.params);
  EXPECT_GT(o.anchored_nodes, 3) << o.reason;
  EXPECT_GT(o.inside_before, 0.85) << "the fixture's shirt is mostly inside already";
  EXPECT_GT(o.outside_before, 0.0) << "and a flap of it is outside";
  EXPECT_TRUE(o.success) << o.reason;
  EXPECT_GT(o.inside_at_release, 0.95);
  EXPECT_EQ(o.outside_after, 0.0);
  std::printf("over the lip: %d nodes, inside %.2f (outside %.2f) -> %.2f at release -> %.2f (outside %.2f): %s\n", o.anchored_nodes,
              o.inside_before, o.outside_before, o.inside_at_release, o.inside_after, o.outside_after, o.reason.c_str());
}

// The door step's press (pipelines/tasks/recover.yaml, crease's since session 19) against the
// paper's light touch (pipelines/tasks/variants/recover_light.yaml), on a scene the loading loop
// left in the sound machine (session 20; tests/fixtures/scenes/shirt_hanging_flap: seed 341, step
// 5, the shirt loaded first, 54% inside and 42% of it outside, hanging over the lower lip in front
// of the panel). Known answers, as the loop found them: the same grasp for both; touched lightly
// (2 N, the tips 1.5 cm past the surface the camera sees) the jaws pinch the hanging sheet
// edge-on, a sliver of it (bite under the 2.0 where the pads start to clamp), and it slips out as
// the push starts; pressed (5 N, 4 cm past) they take more of it face-on, it holds, and the push
// takes the whole shirt in.
TEST(RecoveryPipeline, PressingAHangingFlapPinchesItFaceOnWhereALightTouchSlips) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  const sim::Truth truth = sim::load_truth(std::string(CREASE_SOURCE_DIR) + "/tests/fixtures/scenes/shirt_hanging_flap");
  ASSERT_TRUE(truth.machine);
  // The loop's own view of it: the first door view of seed 341 (noise seed 341 * 1000 + 500 + 1),
  // compared with the model the loop had then (uncarved: on the carved model of session 32 the
  // door step chooses another grasp there).
  const fs::path dir = fs::temp_directory_path() / ("crease_uncarved_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  machine::save_model((dir / "uncarved.pcd").string(), uncarved_sim_model());
  const auto [light, pressed] = plan_two_door_steps(truth, 341501,
                                                    with_model("pipelines/tasks/variants/recover_light.yaml", dir / "uncarved.pcd", dir).string(),
                                                    with_model("pipelines/tasks/recover.yaml", dir / "uncarved.pcd", dir).string());
  fs::remove_all(dir);
  ASSERT_TRUE(light.ok && pressed.ok);
  EXPECT_NEAR((light.pose_W.position - pressed.pose_W.position).norm(), 0.0, 1e-9) << "the same grasp, another touch";
  EXPECT_LT(light.params.descent_force_limit_N, pressed.params.descent_force_limit_N);
  EXPECT_LT(light.params.depth_below_target_m, pressed.params.depth_below_target_m);
  const auto a = sim::judge_grasp(truth, light.pose_W, light.params);
  const auto b = sim::judge_grasp(truth, pressed.pose_W, pressed.params);
  std::printf("light: %d nodes (bite %.2f), %s\npressed: %d nodes (bite %.2f); inside %.2f -> %.2f, outside %.2f -> %.2f: %s\n",
              a.anchored_nodes, a.pinch_face_on, a.reason.c_str(), b.anchored_nodes, b.pinch_face_on, b.inside_before, b.inside_after,
              b.outside_before, b.outside_after, b.reason.c_str());
  EXPECT_GT(a.anchored_nodes, 0) << "the light touch reaches the sheet: " << a.reason;
  EXPECT_LT(a.pinch_face_on, sim::JudgeParams().bite_min) << "but pinches it edge-on";
  EXPECT_TRUE(a.slipped) << a.reason;
  EXPECT_FALSE(a.success);
  EXPECT_GT(b.pinch_face_on, sim::JudgeParams().bite_full) << "the press takes it face-on";
  EXPECT_FALSE(b.slipped) << b.reason;
  EXPECT_GT(b.outside_before, 0.3) << "much of the shirt is outside";
  EXPECT_TRUE(b.success) << b.reason;
  EXPECT_EQ(b.outside_after, 0.0) << "nothing of it is left outside";
  EXPECT_EQ(sim::fraction_in_machine_solid(*truth.machine, b.cloth_nodes_after[0]), 0.0) << "and none of it went into the machine";
}

// The door step's fallback when the cloth left out is a flap lying in the door ring's bore
// (tests/fixtures/scenes/jeans_flap_in_the_bore: the loop's seed 351, step 11, in the 0.40 m cell:
// the jeans 99% inside, 25 of its nodes on the ring's lower lip, 4-6 cm behind the ring's face).
// The flap is too small for a wrinkle path, so both descriptors grasp through their fallback.
// Known answers, as the loop found them: `nearest_to_camera` (recover_nearest_fallback.yaml) takes
// the flap from the front, along the panel's normal, and a finger lands on the ring's face before
// the tips reach the cloth: an empty grasp. `over_the_lip` (recover.yaml) takes it from inside
// the opening, the approach pointing down onto the lip, the jaws closing along it: it pinches
// the flap and the push takes it in.
TEST(RecoveryPipeline, AFlapInTheDoorRingsBoreIsGraspedFromInsideTheOpening) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  const sim::Truth truth = sim::load_truth(std::string(CREASE_SOURCE_DIR) + "/tests/fixtures/scenes/jeans_flap_in_the_bore");
  ASSERT_TRUE(truth.machine);
  const auto& m = *truth.machine;
  // The loop's own view: the third door view of seed 351 (noise seed 351 * 1000 + 500 + 3).
  const auto [front, lip] =
      plan_two_door_steps(truth, 351503, "pipelines/tasks/variants/recover_nearest_fallback.yaml", "pipelines/tasks/recover.yaml");
  ASSERT_TRUE(front.ok && lip.ok);
  const Eigen::Vector3d a_front = front.pose_W.rotation.col(2), a_lip = lip.pose_W.rotation.col(2);
  EXPECT_GT(a_front.dot(-m.front_normal_W), 0.9) << "the front grasp approaches along the panel's normal";
  EXPECT_LT(a_lip.z(), -0.3) << "the lip grasp approaches downward, onto the lower lip";
  EXPECT_GT(a_lip.dot(-m.front_normal_W), 0.2) << "and into the machine, from in front of the opening";
  // The target lies on the flap, inside the opening's radius and behind the ring's face.
  const Eigen::Vector3d t = lip.pose_W.position - m.opening_centre_W;
  const double depth = t.dot(m.front_normal_W), radial = (t - depth * m.front_normal_W).norm();
  EXPECT_LT(radial, m.opening_radius_m);
  EXPECT_GT(depth, 0.0);
  EXPECT_LT(depth, m.lip_depth_m - 0.02);
  const auto a = sim::judge_grasp(truth, front.pose_W, front.params);
  const auto b = sim::judge_grasp(truth, lip.pose_W, lip.params);
  std::printf("from the front: %s\nover the lip: %d nodes (bite %.2f); inside %.3f -> %.3f at release -> %.3f, outside %.3f -> %.3f: %s\n",
              a.reason.c_str(), b.anchored_nodes, b.pinch_face_on, b.inside_before, b.inside_at_release, b.inside_after, b.outside_before,
              b.outside_after, b.reason.c_str());
  std::printf("lip push: %zu tip samples, last depth %.3f, highest tip z %.3f (axis %.3f)\n", lip.params.tip_path_after_close.size(),
              lip.last_tip_depth, lip.highest_tip_z, m.opening_centre_W.z());
  EXPECT_TRUE(a.collision_before_close) << a.reason;
  EXPECT_EQ(a.anchored_nodes, 0) << a.reason;
  EXPECT_FALSE(a.success);
  EXPECT_GT(b.outside_before, 0.0) << "the fixture's jeans have a flap outside";
  EXPECT_GT(b.anchored_nodes, 0) << b.reason;
  EXPECT_TRUE(b.success) << b.reason;
  EXPECT_LT(b.outside_after, b.outside_before);
}

namespace {
// A synthetic door front for `over_the_lip` alone (no registration): the camera looks along +z
// at the machine front 0.40 m ahead (normal toward the camera), the door opening 0.15 m in
// radius centred on the optical axis; the ring's face stands 7 cm proud out to 0.165 m. Cloth:
// `flap` points in the bore on the lower lip (image down = +y), 2 cm above the front; `sheet`
// points hanging outside the ring, 8 cm in front of the panel.
struct DoorFront {
  Frame frame;
  StageBinding binding;
};
DoorFront door_front(int flap, int sheet) {
  const double R = 0.15, front_z = 0.40;
  Cloud c;
  std::vector<float> height;
  std::vector<std::uint8_t> cloth;
  auto add = [&](double x, double y, double h, bool is_cloth) {
    c.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(front_z - h));
    height.push_back(is_cloth ? static_cast<float>(h) : std::numeric_limits<float>::quiet_NaN());
    cloth.push_back(is_cloth ? 1 : 0);
  };
  for (int k = 0; k < 720; ++k) {  // the ring's face and the panel around it
    const double t = 2 * M_PI * k / 720;
    for (double r : {0.152, 0.158, 0.164}) add(r * std::cos(t), r * std::sin(t), 0.07, false);
    for (double r : {0.19, 0.22, 0.26}) add(r * std::cos(t), r * std::sin(t), 0.0, false);
  }
  for (int k = 0; k < flap; ++k) {  // around the bottom of the bore (+y), 3-4.5 cm wide
    const double t = M_PI / 2 + 0.15 * (k % 10 - 4.5) / 4.5, r = 0.13 + 0.0015 * (k / 10 % 10);
    add(r * std::cos(t), r * std::sin(t), 0.02, true);
  }
  for (int k = 0; k < sheet; ++k) add(-0.05 + 0.01 * (k % 10), 0.20 + 0.01 * (k / 10 % 5), 0.08 + 0.0001 * k, true);
  c.width = static_cast<std::uint32_t>(c.points.size());
  c.height = 1;
  DoorFront d;
  Plane front;
  front.normal = -Eigen::Vector3d::UnitZ();
  front.offset = front_z;
  Polygon edge;
  for (int k = 0; k < 48; ++k) edge.vertices.emplace_back(R * std::cos(2 * M_PI * k / 48), R * std::sin(2 * M_PI * k / 48), front_z);
  ScalarField h;
  h.values = height;
  PointMask m;
  m.values = cloth;
  d.frame.put("cloud", c);
  d.frame.put("plane", front);
  d.frame.put("height", h);
  d.frame.put("cloth", m);
  d.frame.put("opening", edge);
  d.binding.stage_id = "fallback";
  d.binding.plugin = "over_the_lip";
  d.binding.inputs = {{"cloud", {"cloud", PortType::cloud}},       {"plane", {"plane", PortType::plane}},
                      {"height", {"height", PortType::scalar_field}}, {"cloth", {"cloth", PortType::point_mask}},
                      {"opening", {"opening", PortType::polygon}}};
  d.binding.outputs = {{"grasp", {"fallback.grasp", PortType::grasp}}};
  return d;
}
std::shared_ptr<Stage> over_the_lip(Registry& registry, const std::map<std::string, ParamValue>& set = {}) {
  const auto& plugin = registry.load("over_the_lip");
  auto stage = plugin.create_stage();
  ParamValues p = ParamValues::defaults(plugin.info.params);
  for (const auto& [k, v] : set) p.set(k, v);
  stage->configure(p);
  return stage;
}
void process(Stage& stage, DoorFront& d) {
  StageContext ctx(d.frame, d.binding, "");
  stage.process(ctx);
}
}  // namespace

// Known answers on the synthetic front: a flap alone in the bore is grasped there, the approach
// 60 deg from straight down toward the machine and the jaws closing along the lip; a sheet
// hanging outside the ring is grasped first, from the front, at its point nearest the camera
// (without the ring check; with it, the nearest point whose jaws stay off the ring),
// whatever lies in the bore (with `otherwise: nothing`, never: the flap is, or nothing); a flap
// under min_points is not a flap; a degenerate opening is an error that says what is wrong.
TEST(OverTheLip, AFlapInTheBoreIsGraspedFromInsideTheOpeningElseTheNearestPoint) {
  Registry registry({CREASE_PLUGIN_DIR});
  auto stage = over_the_lip(registry);
  {
    auto d = door_front(100, 0);
    process(*stage, d);
    ASSERT_FALSE(d.frame.ended) << d.frame.reason;
    const auto& g = d.frame.get<GraspPose>("fallback.grasp");
    const Eigen::Vector2d radial(g.position.x(), g.position.y());
    EXPECT_LT(radial.norm(), 0.15) << "on the flap, inside the opening";
    EXPECT_GT(g.position.y(), 0.12) << "on the lower lip";
    EXPECT_NEAR(g.height_above_floor_m, 0.02, 1e-6);
    const Eigen::Vector3d a = g.rotation.col(2), closing = g.rotation.col(0);
    EXPECT_NEAR(a.y(), std::cos(60 * M_PI / 180), 0.02) << "down onto the lip";
    EXPECT_NEAR(a.z(), std::sin(60 * M_PI / 180), 0.02) << "and into the machine";
    EXPECT_GT(std::abs(closing.x()), 0.98) << "the jaws close along the lip";
  }
  // A sheet out of the bore comes first, whatever lies in it. Its nearest point lies 0.20 m off the
  // axis, where jaws closing down the sheet put a finger over the ring's face: without the ring
  // check that point; with it (the default), a point of the sheet whose jaws stay off the ring.
  auto paper = over_the_lip(registry, {{"avoid_ring", false}});
  for (const int flap : {0, 5, 100}) {
    auto d = door_front(flap, 50), checked = d;
    process(*paper, d);
    process(*stage, checked);
    ASSERT_FALSE(d.frame.ended) << d.frame.reason;
    ASSERT_FALSE(checked.frame.ended) << checked.frame.reason;
    const auto& g = d.frame.get<GraspPose>("fallback.grasp");
    const Cloud& c = d.frame.get<Cloud>("cloud");
    const auto& cloth = d.frame.get<PointMask>("cloth").values;
    double nearest = 1e9;
    for (std::size_t i = 0; i < c.size(); ++i)
      if (cloth[i] && c.points[i].z() < 0.35) nearest = std::min(nearest, static_cast<double>(c.points[i].norm()));
    EXPECT_NEAR(g.position.norm(), nearest, 1e-6) << flap << " flap points: the sheet's point nearest the camera";
    EXPECT_GT(g.rotation.col(2).z(), 0.999) << "approached along the front's normal";
    const auto& h = checked.frame.get<GraspPose>("fallback.grasp");
    const auto ring = selectors::door_ring(d.frame.get<Polygon>("opening"), -Eigen::Vector3d::UnitZ());
    EXPECT_TRUE(selectors::lands_on_ring(ring, g, selectors::RingParams())) << flap;
    EXPECT_FALSE(selectors::lands_on_ring(ring, h, selectors::RingParams())) << flap;
    EXPECT_LT(h.position.z(), 0.35) << flap << " flap points: on the sheet";
    EXPECT_GT(h.rotation.col(2).z(), 0.999);
  }
  {
    auto only_bore = over_the_lip(registry, {{"otherwise", std::string("nothing")}});
    auto d = door_front(0, 50);
    process(*only_bore, d);
    EXPECT_TRUE(d.frame.ended);
    EXPECT_EQ(d.frame.status, "nothing_to_grasp");
    EXPECT_NE(d.frame.reason.find("bore"), std::string::npos) << d.frame.reason;
    auto both = door_front(100, 50);
    process(*only_bore, both);
    ASSERT_FALSE(both.frame.ended) << both.frame.reason;
    EXPECT_GT(both.frame.get<GraspPose>("fallback.grasp").position.z(), 0.37) << "only the bore: the flap, not the sheet";
  }
  {
    auto d = door_front(100, 0);
    Polygon two;
    two.vertices = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()};
    d.frame.put("opening", two);
    try {
      process(*stage, d);
      ADD_FAILURE() << "a two-vertex opening was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("2 vertices"), std::string::npos) << e.what();
    }
  }
}

// The door ring check (plugins/selectors/common/ring_check.hpp), on the synthetic front of
// `door_front` (the opening 0.15 m in radius, the ring's face out to 0.165 m). Known answers: a
// grasp from the front 0.21 m off the axis with the jaws closing radially puts the inner finger
// 0.165-0.175 m off it, over the ring's face; closing tangentially, or 0.25 m off the axis, or deep
// in the bore, it does not; from 0.12 m the outer finger does; a grasp from inside the opening
// with the jaws along the lip (over_the_lip's) does not, nor one approached more than 45 deg off
// the front's normal.
TEST(DoorRing, OpenJawsOverTheRingsFaceLandOnIt) {
  Polygon edge;
  for (int k = 0; k < 48; ++k) edge.vertices.emplace_back(0.15 * std::cos(2 * M_PI * k / 48), 0.15 * std::sin(2 * M_PI * k / 48), 0.40);
  const auto ring = selectors::door_ring(edge, -Eigen::Vector3d::UnitZ());  // the camera at the origin, looking along +z
  EXPECT_NEAR(ring.radius, 0.15, 1e-9);
  EXPECT_NEAR(ring.normal.z(), -1.0, 1e-9) << "turned toward the camera";
  const selectors::RingParams p;
  auto front = [](double y, const Eigen::Vector3d& closing) {
    return GraspPose::from_axes(Eigen::Vector3d(0, y, 0.35), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ().cross(closing));
  };
  const GraspPose radial_on_ring = front(0.21, Eigen::Vector3d::UnitY());
  ASSERT_GT(std::abs(radial_on_ring.closing_axis().y()), 0.999) << "the helper builds the closing axis asked for";
  EXPECT_TRUE(selectors::lands_on_ring(ring, radial_on_ring, p));
  EXPECT_FALSE(selectors::lands_on_ring(ring, front(0.21, Eigen::Vector3d::UnitX()), p)) << "closing along the ring";
  EXPECT_FALSE(selectors::lands_on_ring(ring, front(0.25, Eigen::Vector3d::UnitY()), p)) << "clear of the ring outside";
  EXPECT_FALSE(selectors::lands_on_ring(ring, front(0.08, Eigen::Vector3d::UnitY()), p)) << "deep in the bore";
  EXPECT_TRUE(selectors::lands_on_ring(ring, front(0.12, Eigen::Vector3d::UnitY()), p)) << "the outer finger on the ring from inside";
  const double tilt = 60 * M_PI / 180;
  const Eigen::Vector3d lip_approach(0, std::cos(tilt), std::sin(tilt));
  const GraspPose along_lip = GraspPose::from_axes(Eigen::Vector3d(0, 0.12, 0.38), lip_approach, lip_approach.cross(Eigen::Vector3d::UnitX()));
  ASSERT_GT(std::abs(along_lip.closing_axis().x()), 0.999);
  EXPECT_FALSE(selectors::lands_on_ring(ring, along_lip, p)) << "from inside the opening, the jaws along the lip";
  EXPECT_FALSE(selectors::lands_on_ring(ring, GraspPose::from_axes(Eigen::Vector3d(0, 0.21, 0.35), Eigen::Vector3d(0, 0.8, 0.6),
                                                                   Eigen::Vector3d::UnitX()), p))
      << "approached more than 45 deg off the front's normal: not a descent onto the ring's face";
  Polygon line;
  line.vertices = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d(2, 0, 0)};
  EXPECT_THROW(selectors::door_ring(line, Eigen::Vector3d::UnitZ()), Error);
}

// The ring check in both recovery selectors. `farthest_from_drum_centre` (hand-made candidates):
// the paper's rule takes the farthest, here one whose jaws close radially over the ring's face;
// with the check it ranks last and the farthest clear one is taken; when every candidate lands
// on the ring the frame ends nothing_to_grasp, saying so, for the fallback. `over_the_lip` (the
// synthetic front with a sheet hanging from just outside the ring, steeply, so that its top row
// is nearest the camera and the jaws close down the sheet): without the check it takes the top
// row, its inner finger over the ring's face; with it, the nearest point whose jaws stay off the
// ring, a few cm down the same sheet.
TEST(DoorRing, TheRecoverySelectorsKeepTheOpenJawsOffTheRing) {
  Registry registry({CREASE_PLUGIN_DIR});
  Polygon edge;
  for (int k = 0; k < 48; ++k) edge.vertices.emplace_back(0.15 * std::cos(2 * M_PI * k / 48), 0.15 * std::sin(2 * M_PI * k / 48), 0.40);
  const selectors::DoorRing ring = selectors::door_ring(edge, -Eigen::Vector3d::UnitZ());
  const selectors::RingParams rp;
  auto candidate = [](double x, double y, const Eigen::Vector3d& closing) {
    GraspPose g = GraspPose::from_axes(Eigen::Vector3d(x, y, 0.35), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ().cross(closing));
    g.height_above_floor_m = 0.05;
    return g;
  };
  const GraspPose on_ring = candidate(0, 0.21, Eigen::Vector3d::UnitY()), clear = candidate(0.20, 0, Eigen::Vector3d::UnitY()),
                  near = candidate(0.05, 0.02, Eigen::Vector3d::UnitX());
  ASSERT_TRUE(selectors::lands_on_ring(ring, on_ring, rp));
  ASSERT_FALSE(selectors::lands_on_ring(ring, clear, rp));
  ASSERT_FALSE(selectors::lands_on_ring(ring, near, rp));
  auto select = [&](const std::vector<GraspPose>& candidates, const std::map<std::string, ParamValue>& set, bool bind_opening) {
    const auto& plugin = registry.load("farthest_from_drum_centre");
    auto stage = plugin.create_stage();
    ParamValues p = ParamValues::defaults(plugin.info.params);
    for (const auto& [k, v] : set) p.set(k, v);
    stage->configure(p);
    auto f = std::make_unique<Frame>();
    Cloud cloud;
    cloud.points = {Eigen::Vector3f(0, 0, 0.4f)};
    cloud.width = 1, cloud.height = 1;
    PoseList poses;
    poses.poses = candidates;
    Transform drum;  // the drum centre 0.22 m behind the opening, its z axis into the drum
    drum.X.translation() = Eigen::Vector3d(0, 0, 0.62);
    f->put("cloud", cloud);
    f->put("poses", poses);
    f->put("drum", drum);
    f->put("opening", edge);
    StageBinding b;
    b.stage_id = "select";
    b.plugin = "farthest_from_drum_centre";
    b.inputs = {{"cloud", {"cloud", PortType::cloud}},
                {"poses", {"poses", PortType::pose_list}},
                {"drum", {"drum", PortType::transform}},
                {"opening", {bind_opening ? "opening" : "", PortType::polygon}}};
    b.outputs = {{"grasp", {"select.grasp", PortType::grasp}}, {"ranked", {"select.ranked", PortType::pose_list}}};
    StageContext ctx(*f, b, "");
    stage->process(ctx);
    return f;
  };
  auto ranked_y = [](const Frame& f) {
    std::vector<double> y;
    for (const auto& g : f.get<PoseList>("select.ranked").poses) y.push_back(g.position.y());
    return y;
  };
  const std::vector<GraspPose> three = {near, on_ring, clear};
  {
    auto f = select(three, {}, true);
    ASSERT_FALSE(f->ended) << f->reason;
    EXPECT_NEAR(f->get<GraspPose>("select.grasp").position.x(), 0.20, 1e-12) << "the farthest clear candidate";
    EXPECT_EQ(ranked_y(*f), (std::vector<double>{0.0, 0.02, 0.21})) << "the one on the ring ranks last";
  }
  for (const bool bind : {true, false}) {  // the paper's rule: the check off, or no opening to check against
    auto f = select(three, bind ? std::map<std::string, ParamValue>{{"avoid_ring", false}} : std::map<std::string, ParamValue>{}, bind);
    ASSERT_FALSE(f->ended) << f->reason;
    EXPECT_NEAR(f->get<GraspPose>("select.grasp").position.y(), 0.21, 1e-12) << "the farthest, on the ring";
  }
  {
    auto f = select({on_ring}, {}, true);
    EXPECT_TRUE(f->ended);
    EXPECT_EQ(f->status, "nothing_to_grasp");
    EXPECT_NE(f->reason.find("door ring"), std::string::npos) << f->reason;
  }

  // over_the_lip: a sheet 10 cm wide hanging from 0.19 m off the axis down to 0.30 m, its top 6 cm
  // in front of the panel, falling 5 mm per cm: its top row is nearest the camera, and the jaws
  // close down the sheet (its rows are wider than the 1 cm of height a neighbourhood keeps).
  auto d = door_front(0, 0);
  {
    Cloud c = d.frame.get<Cloud>("cloud");
    auto height = d.frame.get<ScalarField>("height");
    auto cloth = d.frame.get<PointMask>("cloth");
    for (int i = 0; i <= 10; ++i)
      for (int j = 0; j <= 22; ++j) {
        const double x = -0.05 + 0.01 * i, y = 0.19 + 0.005 * j, h = 0.06 - 0.5 * (y - 0.19);
        c.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(0.40 - h));
        height.values.push_back(static_cast<float>(h));
        cloth.values.push_back(1);
      }
    c.width = static_cast<std::uint32_t>(c.points.size());
    d.frame.put("cloud", c);
    d.frame.put("height", height);
    d.frame.put("cloth", cloth);
  }
  auto grasp_of = [&](const std::map<std::string, ParamValue>& set) {
    auto copy = d;
    auto stage = over_the_lip(registry, set);
    process(*stage, copy);
    EXPECT_FALSE(copy.frame.ended) << copy.frame.reason;
    return copy.frame.get<GraspPose>("fallback.grasp");
  };
  // The check with the jaws as the sheet turns them (turn_along_ring: false) takes a point lower
  // on the sheet; turned along the ring (the default), the top row itself, the fingers side by
  // side under the ring.
  const GraspPose without = grasp_of({{"avoid_ring", false}}), with = grasp_of({{"turn_along_ring", false}}), turned = grasp_of({});
  EXPECT_NEAR(without.position.y(), 0.19, 1e-6) << "the sheet's top row, nearest the camera";
  EXPECT_GT(std::abs(without.closing_axis().y()), 0.9) << "the jaws close down the sheet";
  EXPECT_TRUE(selectors::lands_on_ring(ring, without, rp)) << "its inner finger over the ring's face";
  EXPECT_FALSE(selectors::lands_on_ring(ring, with, rp));
  EXPECT_GT(with.position.y(), 0.19) << "lower on the sheet";
  EXPECT_LT(with.position.y(), 0.26) << "but not far down it";
  EXPECT_GT(with.rotation.col(2).z(), 0.999) << "still from the front";
  EXPECT_NEAR(turned.position.y(), 0.19, 1e-6) << "turned: the top row";
  EXPECT_GT(std::abs(turned.closing_axis().x()), 0.999) << "the jaws close along the ring (tangent to it there)";
  EXPECT_FALSE(selectors::lands_on_ring(ring, turned, rp));
  EXPECT_GT(turned.rotation.col(2).z(), 0.999) << "from the front";
}

// The door ring check on a scene the loading loop left (tests/fixtures/scenes/towel_under_the_ring:
// seed 354 in the 0.46 m cell of session 23, step 14: the towel 59% inside and 30% out, a sheet of
// it hanging down the panel from the ring's lower side). No wrinkle path: the fallback grasps.
// Known answers, as the loop found them: without the ring check (variants/recover_no_ring_check.yaml)
// the sheet's point nearest the camera, at the ring's outer edge, the jaws closing down the sheet,
// one finger on the ring's face: "finger collision with door_ring before closing", three times in
// a row in the loop; with it and the jaws kept as the sheet turns them (recover.yaml with
// `turn_along_ring: false`, crease's door step of sessions 23-32) a point a little lower on the same
// sheet, both fingers on the cloth, and the push takes the towel in. With the jaws turned along the
// ring (recover.yaml, since session 33) the nearest point itself, both fingers under the ring, and
// the push takes it in too.
TEST(RecoveryPipeline, TheRingCheckTakesTheSheetUnderTheRingBelowItOrTurnsTheJaws) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  const sim::Truth truth = sim::load_truth(std::string(CREASE_SOURCE_DIR) + "/tests/fixtures/scenes/towel_under_the_ring");
  ASSERT_TRUE(truth.machine);
  const auto& m = *truth.machine;
  const fs::path dir = fs::temp_directory_path() / ("crease_ring_check_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // The loop's own view: the fifth door view of seed 354 (noise seed 354 * 1000 + 500 + 5).
  io::write_pcd((dir / "cloud.pcd").string(), render(truth, 354505), true);
  const DoorPlan unchecked = plan_door_step(truth, dir / "cloud.pcd", "pipelines/tasks/variants/recover_no_ring_check.yaml");
  const DoorPlan checked = plan_door_step(
      truth, dir / "cloud.pcd",
      with_replaced("pipelines/tasks/recover.yaml", "jaws: along_lip}", "jaws: along_lip, turn_along_ring: false}", dir, "unturned.yaml").string());
  const DoorPlan turned = plan_door_step(truth, dir / "cloud.pcd", "pipelines/tasks/recover.yaml");
  fs::remove_all(dir);
  ASSERT_TRUE(unchecked.ok && checked.ok && turned.ok);
  const Eigen::Vector3d n = m.front_normal_W;
  auto radial = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d d = p - m.opening_centre_W;
    return Eigen::Vector3d(d - d.dot(n) * n);
  };
  for (const auto* plan : {&unchecked, &checked, &turned}) EXPECT_GT(plan->pose_W.rotation.col(2).dot(-n), 0.9) << "from the front";
  EXPECT_GT(radial(checked.pose_W.position).norm(), radial(unchecked.pose_W.position).norm()) << "farther out from the ring";
  EXPECT_LT(radial(checked.pose_W.position).norm() - radial(unchecked.pose_W.position).norm(), 0.08) << "on the same sheet, a little lower";
  EXPECT_LT((turned.pose_W.position - unchecked.pose_W.position).norm(), 1e-9) << "turned: the nearest point itself";
  EXPECT_LT(std::abs(turned.pose_W.rotation.col(0).dot(radial(turned.pose_W.position).normalized())), 0.1) << "closing along the ring";
  const auto a = sim::judge_grasp(truth, unchecked.pose_W, unchecked.params);
  const auto b = sim::judge_grasp(truth, checked.pose_W, checked.params);
  const auto t = sim::judge_grasp(truth, turned.pose_W, turned.params);
  const Eigen::Vector3d at_C = truth.X_WC.inverse() * unchecked.pose_W.position;  // the loop's result.json gives it so
  std::printf("without the ring check: %s, at (%.4f %.4f %.4f) in the camera\nwith it: %d nodes (bite %.2f); outside %.3f -> %.3f: %s\n"
              "turned along the ring: %d nodes (bite %.2f); outside %.3f -> %.3f: %s\n",
              a.reason.c_str(), at_C.x(), at_C.y(), at_C.z(), b.anchored_nodes, b.pinch_face_on, b.outside_before, b.outside_after,
              b.reason.c_str(), t.anchored_nodes, t.pinch_face_on, t.outside_before, t.outside_after, t.reason.c_str());
  EXPECT_TRUE(a.collision_before_close) << a.reason;
  EXPECT_EQ(a.collision_with, "door_ring") << a.reason;
  EXPECT_FALSE(a.success);
  EXPECT_GT(b.outside_before, 0.1) << "the fixture's towel hangs out";
  for (const auto* o : {&b, &t}) {
    EXPECT_FALSE(o->collision_before_close) << o->reason;
    EXPECT_GT(o->anchored_nodes, 0) << o->reason;
    EXPECT_TRUE(o->success) << o->reason;
    EXPECT_LT(o->outside_after, o->outside_before);
  }
}

// The fallback's jaws turned along the ring (over_the_lip `turn_along_ring`, since session 33) on
// a scene the loading loop left (tests/fixtures/scenes/jeans_draped_under_the_lip: seed 417, step
// 12, the jeans 7.5% out after the last load, a tongue of it over the door ring's lower lip and
// down the panel under it, 3-6 cm proud; the other clothes, all in the drum, left out). No wrinkle
// path: the fallback grasps from the front. Known answers, as the loop found them: the tongue's
// shape turns the jaws to close up and down it, every such point near the ring puts the upper
// finger on the ring's face, and the ring check falls back to the nearest point: "finger
// collision with door_ring before closing" (the loop then gave up, and the jeans stayed out).
// Turned to close along the ring, both fingers stand under its lip, and the push takes the jeans in.
TEST(RecoveryPipeline, AFlapUnderTheLowerLipIsGraspedWithTheJawsAlongTheRing) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  const sim::Truth truth = sim::load_truth(std::string(CREASE_SOURCE_DIR) + "/tests/fixtures/scenes/jeans_draped_under_the_lip");
  ASSERT_TRUE(truth.machine);
  const auto& m = *truth.machine;
  const fs::path dir = fs::temp_directory_path() / ("crease_turned_jaws_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string shipped = "pipelines/tasks/variants/recover_view_check.yaml";
  const fs::path unturned = with_replaced(shipped, "jaws: along_lip}", "jaws: along_lip, turn_along_ring: false}", dir, "unturned.yaml");
  // The loop's own view: the first door view of seed 417 (noise seed 417 * 1000 + 500 + 1).
  const auto [before, turned] = plan_two_door_steps(truth, 417501, unturned.string(), shipped);
  fs::remove_all(dir);
  ASSERT_TRUE(before.ok && turned.ok);
  const Eigen::Vector3d n = m.front_normal_W;
  auto radial_direction = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d d = p - m.opening_centre_W;
    return Eigen::Vector3d((d - d.dot(n) * n).normalized());
  };
  const double ring_outer = m.opening_radius_m + m.door_ring_wall_m;
  for (const auto* plan : {&before, &turned}) {
    EXPECT_GT(plan->pose_W.rotation.col(2).dot(-n), 0.9) << "from the front";
    const Eigen::Vector3d d = plan->pose_W.position - m.opening_centre_W;
    EXPECT_GT((d - d.dot(n) * n).norm(), ring_outer) << "under the ring";
    EXPECT_LT((d - d.dot(n) * n).norm(), ring_outer + 0.06) << "within a jaw's reach of it";
  }
  const double closing_radial_before = std::abs(before.pose_W.rotation.col(0).dot(radial_direction(before.pose_W.position)));
  const double closing_radial_turned = std::abs(turned.pose_W.rotation.col(0).dot(radial_direction(turned.pose_W.position)));
  const auto a = sim::judge_grasp(truth, before.pose_W, before.params);
  const auto b = sim::judge_grasp(truth, turned.pose_W, turned.params);
  std::printf("closing up and down (|closing . radial| %.2f): %s\nalong the ring (%.2f): %d nodes (bite %.2f); outside %.3f -> %.3f: %s\n",
              closing_radial_before, a.reason.c_str(), closing_radial_turned, b.anchored_nodes, b.pinch_face_on, b.outside_before,
              b.outside_after, b.reason.c_str());
  EXPECT_GT(closing_radial_before, 0.7) << "the tongue's shape closes the jaws up and down it";
  EXPECT_LT(closing_radial_turned, 0.1) << "turned: along the ring";
  EXPECT_TRUE(a.collision_before_close) << a.reason;
  EXPECT_EQ(a.collision_with, "door_ring") << a.reason;
  EXPECT_FALSE(a.success);
  EXPECT_FALSE(b.collision_before_close) << b.reason;
  EXPECT_GT(b.anchored_nodes, 0) << b.reason;
  EXPECT_GT(b.outside_before, 0.05) << "the fixture's jeans hang out";
  EXPECT_TRUE(b.success) << b.reason;
  EXPECT_LT(b.outside_after, 0.01) << b.reason;
}

namespace {
// Misplaced points of `d` and how many lie within 1 cm of a true cloth node out of the machine
// (in front of the panel, outside the door ring's tube: the loop's "hanging out"), camera frame.
std::pair<std::size_t, std::size_t> misplaced_near_cloth_out(const sim::Truth& t, const Cloud& c, const machine::Difference& d) {
  const auto& m = *t.machine;
  std::vector<Eigen::Vector3d> out;
  for (const auto& nodes : t.cloth_nodes)
    for (const auto& p : nodes) {
      const Eigen::Vector3d r = p - m.opening_centre_W;
      const double y = r.dot(m.front_normal_W), radial = (r - y * m.front_normal_W).norm();
      if (y > 0.005 && (radial > m.opening_radius_m + m.door_ring_wall_m || y > m.lip_depth_m + 0.005)) out.push_back(t.X_WC.inverse() * p);
    }
  std::size_t near = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!d.misplaced[i]) continue;
    double best = 1e9;
    for (const auto& q : out) best = std::min(best, (q - c.points[i].cast<double>()).norm());
    near += best < 0.01;
  }
  return {d.misplaced_count, near};
}

// The view check as variants/recover_view_check.yaml sets it.
machine::DifferenceParams view_check_params() {
  machine::DifferenceParams view;
  view.view_threshold_m = 0.02;
  view.reflectance_contrast = 0.35;
  return view;
}

// A saved loop scene rendered as the loop's door view and compared with the model at the true
// pose, by height alone and with the view check as variants/recover_view_check.yaml sets it.
struct ViewCase {
  sim::Truth truth;
  Cloud cloud;
  machine::Difference by_height, with_view;
  std::size_t by_height_near = 0, with_view_near = 0;  // of the misplaced, those on the cloth out
};
ViewCase view_case(const machine::Registrar& reg, const std::string& fixture, std::uint64_t noise_seed) {
  ViewCase v;
  v.truth = sim::load_truth(std::string(CREASE_SOURCE_DIR) + "/tests/fixtures/scenes/" + fixture);
  if (!v.truth.machine) throw Error(fixture + ": not a machine scene");
  v.cloud = render(v.truth, noise_seed);
  v.by_height = reg.difference(v.cloud, truth_X_CM(v.truth), machine::DifferenceParams{});
  v.with_view = reg.difference(v.cloud, truth_X_CM(v.truth), view_check_params());
  v.by_height_near = misplaced_near_cloth_out(v.truth, v.cloud, v.by_height).second;
  v.with_view_near = misplaced_near_cloth_out(v.truth, v.cloud, v.with_view).second;
  std::printf("%s: by height %zu misplaced (%zu on the cloth out); with the view check %zu (%zu on it; %zu compared, %zu by the view)\n",
              fixture.c_str(), v.by_height.misplaced_count, v.by_height_near, v.with_view.misplaced_count, v.with_view_near,
              v.with_view.view_compared, v.with_view.view_misplaced);
  return v;
}
}  // namespace

// The difference map's view check (machine/registration.hpp; variants/recover_view_check.yaml) on
// a scene the loading loop left (tests/fixtures/scenes/jeans_flat_under_the_ring: seed 341 in the
// 0.36 m cell, step 8: the jeans 85% inside and 7% out, hanging down the door ring's outer side and
// lying on the panel under its lower lip), aligned at the true pose. Known answers, as the loop
// found them: by the height difference nothing lies 15 mm in front of the model (the door step
// said nothing hangs, and the episode ended with the jeans out); the view check (2 cm nearer along
// the ray, or 35% off the model's reflectance: the jeans' albedo 0.3 on the panel's 0.7) flags the
// drape, as many points as the door step needs to act (80), and what it flags lies on the cloth
// out. On empty machines (seeds the model was not built from) it flags nothing.
TEST(DrumRegistration, TheViewCheckSeesAClothLyingFlatUnderTheRing) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  const auto model = sim_model();
  ASSERT_FALSE(model.reflectance.empty()) << "crease model fuses the captures' intensity into the model";
  machine::Registrar reg(model, registration_params());
  ASSERT_TRUE(reg.has_reflectance());
  const auto v = view_case(reg, "jeans_flat_under_the_ring", 341502);  // the loop's second door view of seed 341
  const auto& a = v.by_height;
  const auto& b = v.with_view;
  const std::size_t na = a.misplaced_count, nb = b.misplaced_count, nb_near = v.with_view_near;
  EXPECT_LT(na, 80u) << "depth alone does not see it (the door step's min_points)";
  EXPECT_EQ(a.view_compared, 0u) << "off by default";
  EXPECT_GT(b.view_compared, 1000u);
  EXPECT_GE(b.view_misplaced, 80u);
  EXPECT_GE(static_cast<double>(nb_near), 0.9 * static_cast<double>(nb)) << "and what it flags lies on the cloth";
  for (std::uint64_t seed : {2000u, 2001u, 2002u}) {
    sim::SceneSpec spec;
    spec.kind = sim::SceneKind::drum_empty;
    spec.seed = seed;
    const auto e = sim::cached_scene(spec);
    const Cloud ce = render(*e, seed);
    const auto de = reg.difference(ce, truth_X_CM(*e), view_check_params());
    std::printf("%s: %zu compared, %zu by the view\n", spec.id().c_str(), de.view_compared, de.view_misplaced);
    EXPECT_GT(de.view_compared, 1000u);
    EXPECT_EQ(de.view_misplaced, 0u) << spec.id();
  }
}

// A drape whose tip curls off the front is one blob for both tests: the view check counts the
// height test's pixels in the blobs it joins (tests/fixtures/scenes/jeans_tongue_under_the_ring:
// seed 350 in the 0.36 m cell, step 10, the jeans 5% out as a tongue under the door ring's lower
// lip; the scene's other clothes, all inside the drum, left out). Known answers, as the loop found
// them with the uncarved model: by height 45 points lie 15 mm in front of the model (here, the
// jeans alone in one noise draw: 32), too few for the door step (80), and the episode ended with
// the jeans out. The view flags the tongue's flat part above its tip, a blob too small alone (53,
// under 80); joined with the tip, the two are as many as the door step needs, and they lie on the
// cloth out. With the carved model (crease's since session 32) the view alone sees the tongue.
TEST(DrumRegistration, TheViewCheckJoinsTheHeightTestsPixelsToItsBlobs) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  {
    machine::Registrar carved(sim_model(), registration_params());
    const auto v = view_case(carved, "jeans_tongue_under_the_ring", 350503);
    EXPECT_GE(v.with_view.view_misplaced, 80u) << "the carved model: the view alone sees the tongue";
    EXPECT_GE(static_cast<double>(v.with_view_near), 0.9 * static_cast<double>(v.with_view.misplaced_count));
  }
  const auto model = uncarved_sim_model();
  machine::Registrar reg(model, registration_params());
  const auto v = view_case(reg, "jeans_tongue_under_the_ring", 350503);  // the loop's third door view of seed 350
  ASSERT_EQ(v.truth.cloth_nodes.size(), 1u);
  const Cloud& c = v.cloud;
  const auto& a = v.by_height;
  const auto& b = v.with_view;
  const std::size_t na = a.misplaced_count, nb = b.misplaced_count, nb_near = v.with_view_near;
  EXPECT_GT(na, 20u) << "the tongue's tip stands off the front";
  EXPECT_LT(na, 80u) << "depth alone flags too few for the door step (min_points)";
  EXPECT_GT(b.view_misplaced, 0u);
  EXPECT_LT(b.view_misplaced, 80u) << "the view's own blob is under view_min_points: only joined with the tip does it count";
  EXPECT_GE(nb, 80u);
  EXPECT_GE(static_cast<double>(nb_near), 0.9 * static_cast<double>(nb)) << "and what it flags lies on the cloth";
  // The view check's verdicts, pixel by pixel, for its debug image (view_check.png).
  ASSERT_EQ(b.view_class.size(), c.size());
  std::size_t by_view = 0, by_height = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    by_view += b.view_class[i] == static_cast<std::uint8_t>(machine::ViewClass::misplaced_view);
    by_height += b.view_class[i] == static_cast<std::uint8_t>(machine::ViewClass::flagged_height);
  }
  EXPECT_EQ(by_view, b.view_misplaced);
  EXPECT_EQ(by_height + by_view, nb);
  EXPECT_TRUE(a.view_class.empty()) << "the check is off by default";
}

// The view check's intensity half needs a model with reflectance: a model without one is refused
// when the stage is configured, saying what is missing and how to get it; the range half alone
// (view_threshold) takes any model.
TEST(DrumRegistration, TheReflectanceCheckRefusesAModelWithoutReflectance) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  machine::MachineModel plain = sim_model();
  plain.reflectance.clear();
  const fs::path dir = fs::temp_directory_path() / ("crease_plain_model_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  machine::save_model((dir / "plain.pcd").string(), plain);
  Registry registry({CREASE_PLUGIN_DIR});
  auto configure = [&](double contrast, double view) {
    const fs::path f = dir / "door.yaml";
    std::ofstream(f) << "crease: 1\nname: door\nsource:\n  plugin: picoflexx\n  params: {scene: drum_empty, seed: 1, frames: 1}\n"
                     << "stages:\n  - id: segment\n    plugin: drum_registration\n    params: {model: " << (dir / "plain.pcd").string()
                     << ", reflectance_contrast: " << contrast << ", view_threshold: " << view << "}\n";
    Pipeline pipeline(load_pipeline(f.string(), registry, LoadOptions{}));  // stages are configured here
  };
  try {
    configure(0.35, 0.02);
    ADD_FAILURE() << "a model without reflectance was accepted for the reflectance check";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("no reflectance"), std::string::npos) << msg;
    EXPECT_NE(msg.find("plain.pcd"), std::string::npos) << msg;
    EXPECT_NE(msg.find("crease model"), std::string::npos) << msg;
  }
  EXPECT_NO_THROW(configure(0.0, 0.02));
  fs::remove_all(dir);
}

// The look from below the lower lip (drum_registration `under_lip_look`, the loop's door step
// since session 32) on a scene the loading loop left (tests/fixtures/scenes/towel_draped_under_the_lip:
// seed 434, step 9, the towel 3.6% out after the last load, draped over the door ring's lower lip
// and down the panel right under it, 0.5-3 cm proud; the other clothes, all in the drum, left
// out). Known answers, as the loop found them: from the door pose the ring hides that panel (3 of
// the towel's pixels in view, all on the ring's silhouette) and the door step says nothing hangs.
// With the look, the camera goes under the lip's edge, sees the drape, and the door step grasps:
// what it flags lies on the towel out. Without the look (under_lip_look: 0), nothing to recover.
TEST(RecoveryPipeline, ADrapeUnderTheLowerLipIsSeenFromBelowTheLip) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  Registry registry({CREASE_PLUGIN_DIR});
  const sim::Truth truth = sim::load_truth(std::string(CREASE_SOURCE_DIR) + "/tests/fixtures/scenes/towel_draped_under_the_lip");
  const fs::path dir = save_scene(truth, "under_lip");
  // The loop's door step, with its includes made absolute so that a copy can change one parameter.
  const std::string shipped = std::string(CREASE_SOURCE_DIR) + "/pipelines/tasks/variants/recover_view_check.yaml";
  std::string text;
  {
    std::ifstream in(shipped);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  for (std::size_t at; (at = text.find("../../common/")) != std::string::npos;)
    text.replace(at, 13, std::string(CREASE_SOURCE_DIR) + "/pipelines/common/");
  ASSERT_NE(text.find("under_lip_look: 0.06"), std::string::npos) << "the loop's door step looks from 6 cm under the lip's edge";
  auto run = [&](const std::string& descriptor) {
    const fs::path f = dir / "door.yaml";
    std::ofstream(f) << descriptor;
    LoadOptions lo;
    lo.source_params["replay"] = dir.string();
    auto spec = load_pipeline(f.string(), registry, lo);
    Pipeline p(spec);
    Frame frame;
    EXPECT_TRUE(p.next(frame));
    p.process(frame, "");
    return std::make_pair(std::move(frame), spec.source.id);
  };
  {
    std::string off = text;
    off.replace(off.find("under_lip_look: 0.06"), 20, "under_lip_look: 0");
    const auto [f, source] = run(off);
    EXPECT_EQ(f.status, "nothing_to_recover") << f.reason;
    EXPECT_EQ(f.looks, 0);
  }
  const auto [f, source] = run(text);
  ASSERT_EQ(f.looks, 1) << f.status << ": " << f.reason;
  EXPECT_EQ(f.status, "ok") << f.reason;
  const auto& rep = f.get<Report>("segment.registration");
  ASSERT_TRUE(rep.number("accepted"));
  EXPECT_EQ(*rep.number("accepted"), 1.0) << "the view from below registers";
  const Cloud& c = f.get<Cloud>(source + ".cloud");
  ASSERT_TRUE(c.X_WS.has_value());
  const double ring_edge_z = truth.machine->opening_centre_W.z() - truth.machine->opening_radius_m - truth.machine->door_ring_wall_m;
  EXPECT_LT(truth.X_WC.translation().z(), ring_edge_z + 0.15) << "the fixture's door pose";
  EXPECT_GT(truth.X_WC.translation().z(), ring_edge_z) << "the door pose looks from above the lip's edge";
  EXPECT_NEAR(c.X_WS->translation().z(), ring_edge_z - 0.06, 0.01) << "the look: 6 cm under the lip's edge";
  // What the door step flags on the view from below lies on the towel out.
  sim::Truth seen = truth;
  seen.X_WC = *c.X_WS;
  machine::Difference d;
  d.misplaced = f.get<PointMask>("segment.cloth").values;
  d.misplaced_count = static_cast<std::size_t>(std::count(d.misplaced.begin(), d.misplaced.end(), 1));
  const auto [flagged, near] = misplaced_near_cloth_out(seen, c, d);
  std::printf("from below the lip: %zu flagged, %zu within 1 cm of the towel out\n", flagged, near);
  EXPECT_GE(flagged, 80u);
  EXPECT_GE(static_cast<double>(near), 0.9 * static_cast<double>(flagged));
  ASSERT_TRUE(f.has("execute.grasp"));
  fs::remove_all(dir);
}

// `bore_inside` (beyond the paper): cloth lying in the door ring's bore is in the machine, as the
// loop's judge counts it (sim::fraction_hanging_out: in front of the panel and outside the ring's
// tube), not misplaced. Known answers, from the truth of every machine scene the loading loop
// left in tests/fixtures/scenes, each door view compared at the true pose with the loop's view
// check, with and without it: the ring's face is measured on the model (the simulated machine's
// stands 7 cm proud); the jeans of seed 423 (0.32 m cell, before its step 13), nothing of them out
// but a flap on the ring's lower lip, inside its tube, flag as many points as the door step acts on
// (80) and, with the bore inside, too few; in every scene with cloth out, what is flagged on the
// cloth out stays (at most 5% fewer, and a view that flagged 80 there still does); and every point
// it leaves out lies inside the ring's tube by the truth's geometry.
TEST(DrumRegistration, ClothInTheDoorRingsBoreIsInsideWithBoreInside) {
  if (!fs::exists(kModel)) GTEST_SKIP() << "the simulated machine model was not built: " << kModel;
  machine::Registrar reg(sim_model(), registration_params());
  EXPECT_NEAR(reg.ring_face_height(), 0.07, 0.01) << "the simulated machine's door ring stands 7 cm proud of the panel";
  const machine::DifferenceParams paper = view_check_params();
  machine::DifferenceParams bore = paper;
  bore.bore_inside = true;
  int scenes_out = 0;
  for (const auto& entry : fs::directory_iterator(std::string(CREASE_SOURCE_DIR) + "/tests/fixtures/scenes")) {
    const sim::Truth t = sim::load_truth(entry.path().string());
    if (!t.machine) continue;
    const auto& m = *t.machine;
    double out = 0;
    for (const auto& nodes : t.cloth_nodes) out = std::max(out, sim::fraction_hanging_out(m, nodes));
    const Cloud c = render(t, 4231);
    const auto a = reg.difference(c, truth_X_CM(t), paper);
    const auto b = reg.difference(c, truth_X_CM(t), bore);
    const auto near_a = misplaced_near_cloth_out(t, c, a).second, near_b = misplaced_near_cloth_out(t, c, b).second;
    const std::string name = entry.path().filename().string();
    std::printf("%-28s out %.3f: misplaced %zu (%zu on the cloth out) -> %zu (%zu), %zu in the bore\n", name.c_str(), out,
                a.misplaced_count, near_a, b.misplaced_count, near_b, b.in_bore);
    EXPECT_EQ(a.in_bore, 0u) << name << ": off by default";
    EXPECT_LE(b.misplaced_count, a.misplaced_count) << name;
    // What it leaves out lies in the ring's tube (radially inside its wall, no farther out than its face).
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!a.misplaced[i] || b.misplaced[i]) continue;
      const Eigen::Vector3d r = t.X_WC * c.points[i].cast<double>() - m.opening_centre_W;
      const double y = r.dot(m.front_normal_W), radial = (r - y * m.front_normal_W).norm();
      EXPECT_LT(radial, m.opening_radius_m + 0.005) << name << " point " << i;
      EXPECT_LT(y, m.lip_depth_m + 0.01) << name << " point " << i;
    }
    if (out > 0.01) {
      ++scenes_out;
      EXPECT_GE(static_cast<double>(near_b), 0.95 * static_cast<double>(near_a)) << name << ": the cloth out stays flagged";
      if (near_a >= 80) EXPECT_GE(b.misplaced_count, 80u) << name << ": as many as the door step acts on";
    }
    if (name == "jeans_flap_in_the_bore_423") {
      EXPECT_EQ(out, 0.0) << "nothing of the jeans is out";
      EXPECT_GE(a.misplaced_count, 80u) << "the paper's difference flags the flap in the bore";
      EXPECT_LT(b.misplaced_count, 80u) << "inside the bore, too few for the door step";
      EXPECT_GT(b.in_bore, 80u);
    }
  }
  EXPECT_GE(scenes_out, 5) << "the fixtures with cloth out";
}
