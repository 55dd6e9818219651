// The crease executable's exit codes and outputs, run as a user would.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sys/wait.h>
#include <tuple>
#include <vector>

namespace fs = std::filesystem;

namespace {
struct Run {
  int code;
  std::string out;
};
Run run(const std::string& args) {
  std::string cmd = "CREASE_PLUGIN_PATH=" CREASE_TEST_PLUGIN_DIR " " CREASE_EXE " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}
std::string fixture(const std::string& n) { return std::string(CREASE_TEST_FIXTURES) + "/pipelines/" + n; }
std::string pipeline(const std::string& n) { return std::string(CREASE_SOURCE_DIR) + "/pipelines/" + n; }
nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(std::ifstream(p)); }
fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("crease_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A fixture task with `from` replaced by `to`, written to `out`; written elsewhere, so its relative
// paths (../scenes/, ../../../pipelines/) are made absolute. False (and why) when a piece is missing.
::testing::AssertionResult fixture_task_edited(const std::string& task, const std::string& from, const std::string& to, const fs::path& out) {
  std::ifstream in(task);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::pair<std::string, std::string>> edits = {{from, to},
                                                            {"../scenes/", std::string(CREASE_TEST_FIXTURES) + "/scenes/"},
                                                            {"../../../pipelines/", std::string(CREASE_SOURCE_DIR) + "/pipelines/"}};
  for (const auto& [a, b] : edits) {
    const auto p = text.find(a);
    if (p == std::string::npos) return ::testing::AssertionFailure() << "'" << a << "' is not in " << task;
    text.replace(p, a.size(), b);
  }
  std::ofstream(out) << text;
  return ::testing::AssertionSuccess();
}

// Runs the task tests/fixtures/tasks/NAME.yaml (one episode) into DIR: its episode.json, or null
// with a failure when the run fails.
nlohmann::json fixture_episode(const std::string& name, const fs::path& dir, int seed) {
  const auto r = run("task " + std::string(CREASE_TEST_FIXTURES) + "/tasks/" + name + ".yaml --quiet --output " + dir.string());
  if (r.code != 0) {
    ADD_FAILURE() << name << ": exit " << r.code << "\n" << r.out;
    return nullptr;
  }
  return read_json(dir / ("episode_" + std::to_string(seed)) / "episode.json");
}
}  // namespace

TEST(Cli, HelpOnEverySubcommand) {
  for (const char* c : {"run", "validate", "plugins", "describe", "docs", "bench"}) {
    auto r = run(std::string(c) + " --help");
    EXPECT_EQ(r.code, 0) << c;
    EXPECT_NE(r.out.find("usage: crease"), std::string::npos) << c << ": " << r.out;
  }
  EXPECT_EQ(run("--help").code, 0);
}

TEST(Cli, UsageErrorsExit2) {
  EXPECT_EQ(run("").code, 2);
  auto r = run("frobnicate");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("unknown command 'frobnicate'"), std::string::npos);
  EXPECT_EQ(run("run").code, 2);
  EXPECT_EQ(run("run x.yaml --bogus").code, 2);
}

TEST(Cli, ValidateGoodAndBad) {
  EXPECT_EQ(run("validate " + fixture("good.yaml")).code, 0);
  auto r = run("validate " + fixture("many_errors.yaml"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("4 problems"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("many_errors.yaml:7:"), std::string::npos) << r.out;
}

TEST(Cli, RunExitCodes) {
  EXPECT_EQ(run("run " + fixture("ends_frame.yaml") + " --quiet").code, 1);  // ran, found nothing
  auto r = run("run " + fixture("fails.yaml"));
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.out.find("probe asked to fail"), std::string::npos) << r.out;
}

TEST(Cli, PluginsAndDescribe) {
  auto r = run("plugins");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("probe"), std::string::npos);
  EXPECT_NE(r.out.find("bin"), std::string::npos);  // the real plugins next to the executable
  auto d = run("describe probe");
  EXPECT_EQ(d.code, 0);
  EXPECT_NE(d.out.find("gain : real = 1"), std::string::npos) << d.out;
  EXPECT_NE(d.out.find("cloud : cloud"), std::string::npos) << d.out;
  auto u = run("describe probx");
  EXPECT_EQ(u.code, 2);
  EXPECT_NE(u.out.find("did you mean 'probe'"), std::string::npos) << u.out;
}

// Robots and sensors are plugins: listed with their kinds, described with what they provide.
TEST(Cli, RobotAndSensorPluginsAreListedAndDescribed) {
  auto r = run("plugins");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("baxter                   robot"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("picoflexx                sensor"), std::string::npos) << r.out;
  auto d = run("describe baxter");
  ASSERT_EQ(d.code, 0) << d.out;
  for (const char* want : {"baxter (robot)", "camera_pose : transform", "observe_joints : list of real", "hand_eye : list of real",
                           "arm : string = \"right\"", "arm: baxter right, 7 joints (elbow: right_e1)", "right_w2",
                           "gripper: fingers 0.1127 m long", "bin lift: 0.60 m"})
    EXPECT_NE(d.out.find(want), std::string::npos) << want << "\n" << d.out;
  // The default observation pose puts the camera above the bin, looking down.
  const auto at = d.out.find("looking along (");
  ASSERT_NE(at, std::string::npos) << d.out;
  double zx = 0, zy = 0, zz = 0;
  ASSERT_EQ(std::sscanf(d.out.c_str() + at, "looking along (%lf, %lf, %lf)", &zx, &zy, &zz), 3) << d.out;
  EXPECT_LT(zz, -0.95) << d.out;
  auto s = run("describe picoflexx");
  ASSERT_EQ(s.code, 0) << s.out;
  EXPECT_NE(s.out.find("picoflexx (sensor)"), std::string::npos) << s.out;
  auto g = run("describe grasp_waypoints");
  EXPECT_NE(g.out.find("needs: a robot"), std::string::npos) << g.out;
}

TEST(Cli, UnknownRobotAndMisplacedKindsFailValidation) {
  auto r = run("validate " + fixture("robots/unknown_robot.yaml"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("unknown_robot.yaml:5:11"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("unknown robot 'kuka_iiwa'; known robots: baxter"), std::string::npos) << r.out;
  r = run("validate " + fixture("robots/planner_without_robot.yaml"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("planner_without_robot.yaml:14:13"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("this stage drives an arm: the descriptor needs a 'robot:' (known robots: baxter"), std::string::npos) << r.out;
  r = run("validate " + fixture("robots/wrong_kinds.yaml"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("plugin is a segmenter, not a robot"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("plugin is a source, not a sensor (a plain source goes under 'source:')"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("a robot plugin can only be used under 'robot:'"), std::string::npos) << r.out;
  // The judge's scene is a port: a source without one is refused at load, naming the input.
  r = run("validate " + fixture("robots/judge_without_scene.yaml"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("judge_without_scene.yaml:12:5: stage 'judge' (grasp_judge): key 'inputs.scene': input port 'scene' (scene) is not connected"),
            std::string::npos) << r.out;
  // The executed descriptors name their robot and validate.
  EXPECT_EQ(run("validate " + pipeline("sim/bin_picking_execute.yaml")).code, 0);
}

TEST(Cli, BadInputFilesAreRefusedWithTheirPath) {
  auto dir = temp_dir("bad");
  std::ofstream(dir / "empty.pcd").close();
  std::ofstream(dir / "junk.pcd") << "this is not a point cloud\n";
  auto r = run("run " + pipeline("bin_picking.yaml") + " --input " + (dir / "empty.pcd").string());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.out.find("empty.pcd': the file is empty"), std::string::npos) << r.out;
  r = run("run " + pipeline("bin_picking.yaml") + " --input " + (dir / "junk.pcd").string());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.out.find("junk.pcd"), std::string::npos) << r.out;
  r = run("run " + pipeline("bin_picking.yaml") + " --input /no/such/file.pcd");
  EXPECT_EQ(r.code, 3) << r.out;  // the input is wrong, not the pipeline
  EXPECT_NE(r.out.find("input '/no/such/file.pcd' does not exist"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("problem in"), std::string::npos) << r.out;
}

TEST(Cli, MainJobWritesResultAndPictures) {
  auto dir = temp_dir("main");
  auto r = run("run " + pipeline("bin_picking.yaml") + " --output " + dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream f(dir / "result.json");
  ASSERT_TRUE(f.good());
  auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["status"], "ok");
  ASSERT_TRUE(j["grasp"].is_object());
  EXPECT_EQ(j["grasp"]["position"].size(), 3u);
  EXPECT_EQ(j["grasp"]["orientation_xyzw"].size(), 4u);
  for (const char* axis : {"approach_axis", "sliding_axis", "closing_axis"}) {
    double n = 0;
    for (double x : j["grasp"][axis]) n += x * x;
    EXPECT_NEAR(n, 1.0, 1e-6) << axis;
  }
  EXPECT_GE(j["candidates"].size(), 1u);
  EXPECT_TRUE(j["timings_ms"].contains("total"));
  EXPECT_TRUE(j["timings_ms"].contains("segment"));
  for (const char* png : {"segment_segmentation.png", "wrinkledness_wrinkledness.png", "convexity_convexity.png",
                          "curvature_curvature.png", "depth_depth.png", "entropy_entropy.png", "paths_graph.png",
                          "paths_splines.png", "poses_frames.png", "poses_frames.ply", "select_grasp.png"})
    EXPECT_TRUE(fs::exists(dir / png)) << png;
}

// `crease sim` writes a scene in the recordings' format; the bin-picking descriptor runs on it
// unchanged.
TEST(Cli, SimulatedSceneLooksLikeARecordingAndRunsUnchanged) {
  auto dir = temp_dir("sim");
  auto r = run("sim --scene bin --cloth small_towel --seed 7 --output " + (dir / "scene").string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f : {"cloud.pcd", "truth.json", "cloth_0.ply", "static.ply", "depth.png"})
    EXPECT_TRUE(fs::exists(dir / "scene" / f)) << f;
  std::ifstream pcd(dir / "scene" / "cloud.pcd");
  std::string line, header;
  for (int i = 0; i < 11 && std::getline(pcd, line); ++i) header += line + "\n";
  for (const char* expected : {"FIELDS x y z noise intensity gray", "SIZE 4 4 4 4 2 1", "TYPE F F F F U U", "WIDTH 224",
                               "HEIGHT 171", "POINTS 38304", "DATA ascii"})
    EXPECT_NE(header.find(expected), std::string::npos) << expected << " in\n" << header;
  auto truth = nlohmann::json::parse(std::ifstream(dir / "scene" / "truth.json"));
  EXPECT_EQ(truth["scene_id"], "sim:bin:small_towel:default:7");
  EXPECT_TRUE(truth.contains("camera_optical_frame_in_world"));
  EXPECT_TRUE(truth.contains("bin"));
  auto out = dir / "run";
  r = run("run " + pipeline("bin_picking.yaml") + " --input " + (dir / "scene" / "cloud.pcd").string() + " --output " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(std::ifstream(out / "result.json"));
  EXPECT_EQ(j["status"], "ok") << j.dump();
  EXPECT_TRUE(j["grasp"].is_object());
  r = run("sim --scene pool --output " + dir.string());
  EXPECT_EQ(r.code, 2) << r.out;  // a usage error, as in every crease command
  EXPECT_NE(r.out.find("unknown scene kind 'pool'"), std::string::npos) << r.out;
  EXPECT_EQ(run("sim --seed -3 --output " + dir.string()).code, 2);
  EXPECT_EQ(run("sim --count 2x --output " + dir.string()).code, 2);
  r = run("sim --scene bin --lower 0.2 --output " + dir.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--lower is for machine scenes"), std::string::npos) << r.out;
  EXPECT_EQ(run("sim --scene drum_empty --lower 2 --output " + dir.string()).code, 2) << "at most 1 m";
}

// `crease model` fuses captures of the empty machine and carves what another capture saw past
// (the mixed pixels at the door ring's edges); --carve 0 keeps every point; a margin out of range
// is a usage error. Captures as the sim machine's model is built: from the door pose and lower.
TEST(Cli, ModelCarvesWhatAnotherCaptureSawPast) {
  auto dir = temp_dir("model");
  ASSERT_EQ(run("sim --scene drum_empty --seed 3100 --count 3 --binary --output " + (dir / "captures").string()).code, 0);
  ASSERT_EQ(run("sim --scene drum_empty --seed 3103 --count 2 --lower 0.2 --binary --output " + (dir / "captures").string()).code, 0);
  auto low = nlohmann::json::parse(std::ifstream(dir / "captures" / "drum_empty_3103" / "truth.json"));
  EXPECT_LT(low["camera_optical_frame_in_world"]["position"][2].get<double>(), 0.5) << "the lowered capture's camera";
  auto r = run("model --output " + (dir / "m.pcd").string() + " " + (dir / "captures").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(dir / "m.yaml"));
  const auto at = r.out.find("carved ");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_GT(std::stoi(r.out.substr(at + 7)), 0) << r.out;
  r = run("model --carve 0 --output " + (dir / "plain.pcd").string() + " " + (dir / "captures").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.find("carved "), std::string::npos) << r.out;
  r = run("model --carve 5 --output " + (dir / "bad.pcd").string() + " " + (dir / "captures").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--carve must be"), std::string::npos) << r.out;
}

// Simulated scene -> perception -> Baxter execution -> judge, in one descriptor.
TEST(Cli, SimulatedGraspIsPlannedAndJudged) {
  auto dir = temp_dir("simexec");
  auto r = run("run " + pipeline("sim/bin_picking_execute.yaml") + " --output " + dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(std::ifstream(dir / "result.json"));
  ASSERT_TRUE(j["reports"].contains("judge.outcome")) << j.dump();
  ASSERT_TRUE(j["reports"].contains("execute.execution")) << j.dump();
  EXPECT_TRUE(j["reports"]["judge.outcome"]["success"].is_number());
  EXPECT_EQ(j["reports"]["judge.outcome"]["scene"], "sim:bin:towel:default:1");
  EXPECT_TRUE(j["reports"]["execute.execution"]["reachable"].is_number());
  EXPECT_FALSE(j["reports"]["execute.execution"]["reason"].get<std::string>().empty());
  // Candidates are the selector's choices, not the planner's tool path (362 poses before #10).
  ASSERT_GE(j["candidates"].size(), 1u);
  EXPECT_LT(j["candidates"].size(), 100u) << j["candidates"].size();
  bool among = false;
  for (const auto& c : j["candidates"]) among |= c["position"] == j["grasp"]["position"];
  EXPECT_TRUE(among) << "the executed grasp is one of the candidates";
  EXPECT_TRUE(fs::exists(dir / "execute_trajectory.csv"));
  EXPECT_TRUE(fs::exists(dir / "execute_joints.png"));
}

// A bin pipeline on the simulated Baxter with the given selector and planner parameters.
static std::string bin_execute_descriptor(const fs::path& dir, const std::string& name, const std::string& select,
                                          const std::string& execute_params, bool judged = false) {
  const fs::path file = dir / (name + ".yaml");
  std::ofstream(file) << "crease: 1\nname: " << name << "\nrobot: {plugin: baxter}\n"
                      << "sensor: {plugin: picoflexx, params: {scene: bin, cloth: towel, seed: 1, frames: 1}}\n"
                      << "stages:\n"
                      << "  - {id: segment, plugin: bin, params: {bin_length: 0.54, bin_width: 0.42, bin_depth: 0.10}}\n"
                      << "  - {include: " << CREASE_SOURCE_DIR << "/pipelines/common/cues.yaml, params: {entropy: {threshold: 0.65}}}\n"
                      << "  - {include: " << CREASE_SOURCE_DIR << "/pipelines/common/wrinkle_grasps.yaml}\n"
                      << "  - {id: select, " << select << "}\n"
                      << "  - {id: execute, plugin: grasp_waypoints, params: " << execute_params << "}\n"
                      << (judged ? "  - {id: judge, plugin: grasp_judge}\n" : "");
  return file.string();
}

// A lift beyond the arm's reach: kept when the arm rose at least `min_lift` before it stalled
// (whether the cloth cleared the rim is the judge's call), refused as unreachable otherwise.
TEST(Cli, ALiftThatStallsHighEnoughIsKeptAndOneThatDoesNotIsRefused) {
  auto dir = temp_dir("lift");
  auto descriptor = [&](const std::string& name, const std::string& execute_params) {
    return bin_execute_descriptor(dir, name, "plugin: highest_above_floor", execute_params);
  };
  auto r = run("run " + descriptor("kept", "{lift_height: 1.45}") + " --output " + (dir / "kept").string());
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(std::ifstream(dir / "kept" / "result.json"));
  const auto& e = j["reports"]["execute.execution"];
  EXPECT_EQ(e["reachable"], 1) << e.dump();
  ASSERT_TRUE(e.contains("lift_short_of_target_m")) << "1.45 m is beyond what the Baxter tracks from the bin: " << e.dump();
  EXPECT_GT(e["lift_short_of_target_m"].get<double>(), 0.002);
  EXPECT_LT(e["lift_short_of_target_m"].get<double>(), 1.45 - 0.25) << "it rose at least min_lift";
  r = run("run " + descriptor("refused", "{lift_height: 1.45, min_lift: 1.4}") + " --output " + (dir / "refused").string());
  j = nlohmann::json::parse(std::ifstream(dir / "refused" / "result.json"));
  EXPECT_EQ(j["status"], "unreachable") << j.dump();
  EXPECT_EQ(j["reason"].get<std::string>().rfind("lift: ", 0), 0u) << j["reason"];  // stalled or timed out on the lift
}

// The planner's press_force is how its descent ends; the judge simulates that descent, not its own
// default (2 N): the execution report carries the press, and the judge stops the tips there.
TEST(Cli, TheJudgeSimulatesTheDescentThePlannerPlanned) {
  auto dir = temp_dir("press");
  const auto descriptor = bin_execute_descriptor(dir, "press", "plugin: highest_above_floor", "{press_force: 5.0}", true);
  auto r = run("run " + descriptor + " --output " + (dir / "press").string());
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(std::ifstream(dir / "press" / "result.json"));
  ASSERT_TRUE(j["reports"].contains("judge.outcome")) << j.dump();
  const auto& e = j["reports"]["execute.execution"];
  const auto& o = j["reports"]["judge.outcome"];
  EXPECT_EQ(e["press_force_N"], 5.0) << e.dump();
  EXPECT_EQ(o["descent_force_limit_N"], 5.0) << "the judge kept its own descent: " << o.dump();
  EXPECT_EQ(o["tip_depth_past_target_m"].is_number(), true);
}

// The planner falls back along the selector's ranking: two poses out of reach ranked first, the
// arm executes the first real candidate it reaches (rehearsed on the model first), and the result
// names the grasp executed; with max_candidates 1 the selected grasp alone is tried, and refused.
TEST(Cli, APlannerFallsBackAlongTheRankingWhenTheSelectedGraspIsOutOfReach) {
  auto dir = temp_dir("ranked");
  auto descriptor = [&](const std::string& name, const std::string& execute_params) {
    return bin_execute_descriptor(dir, name, "plugin: unreachable_first, params: {unreachable: 2}", execute_params);
  };
  auto r = run("run " + descriptor("ranked", "{}") + " --output " + (dir / "ranked").string());
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(std::ifstream(dir / "ranked" / "result.json"));
  ASSERT_EQ(j["status"], "ok") << j.dump();
  const auto& e = j["reports"]["execute.execution"];
  EXPECT_EQ(e["reachable"], 1) << e.dump();
  EXPECT_EQ(e["candidate_rank"], 2) << "the first two are 2.5 m away: " << e.dump();
  EXPECT_EQ(e["candidates_tried"], 3) << e.dump();
  EXPECT_NE(e["selected_grasp_failure"].get<std::string>().find("unreachable"), std::string::npos) << e.dump();
  // The result's grasp is the one executed: the first candidate the selector was given.
  ASSERT_FALSE(j["candidates"].empty());
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(j["grasp"]["position"][k].get<double>(), j["candidates"][0]["position"][k].get<double>(), 1e-9) << j["grasp"].dump();
  EXPECT_LT(j["grasp"]["position"][2].get<double>(), 2.0) << "the executed grasp is not one of the far poses";
  r = run("run " + descriptor("alone", "{max_candidates: 1}") + " --output " + (dir / "alone").string());
  j = nlohmann::json::parse(std::ifstream(dir / "alone" / "result.json"));
  EXPECT_EQ(j["status"], "unreachable") << j.dump();
  EXPECT_EQ(j["reason"].get<std::string>().find("next-ranked"), std::string::npos) << "only the selected grasp was tried: " << j["reason"];
  r = run("run " + descriptor("none", "{max_candidates: 2}") + " --output " + (dir / "none").string());
  j = nlohmann::json::parse(std::ifstream(dir / "none" / "result.json"));
  EXPECT_EQ(j["status"], "unreachable") << j.dump();
  EXPECT_NE(j["reason"].get<std::string>().find("the 1 next-ranked candidates are out of reach too"), std::string::npos) << j["reason"];
}

// `crease judge` on a saved scene: the pipeline's own result.json, a hand-written grasp in the
// air (world frame), and bad input.
TEST(Cli, JudgeAnyGraspOnASavedScene) {
  auto dir = temp_dir("judge");
  auto r = run("sim --scene bin --cloth small_towel --seed 7 --output " + (dir / "scene").string());
  ASSERT_EQ(r.code, 0) << r.out;
  r = run("run " + pipeline("bin_picking.yaml") + " --input " + (dir / "scene" / "cloud.pcd").string() + " --output " + (dir / "run").string());
  ASSERT_EQ(r.code, 0) << r.out;
  r = run("judge --scene " + (dir / "scene").string() + " --grasp " + (dir / "run" / "result.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["success"].is_number_integer()) << r.out;
  EXPECT_TRUE(j["success"] == 0 || j["success"] == 1);
  EXPECT_FALSE(j["reason"].get<std::string>().empty());
  EXPECT_EQ(j["scene"], "sim:bin:small_towel:default:7");
  EXPECT_EQ(j["pinch_model"], "force_limited");
  EXPECT_DOUBLE_EQ(j["open_gap_m"].get<double>(), 0.07);  // the Baxter's
  // Half a metre above the bin, pointing down: nothing to pinch.
  {
    std::ofstream g(dir / "air.json");
    g << R"({"position": [0, 0, 0.7], "approach_axis": [0, 0, -1], "sliding_axis": [1, 0, 0]})";
  }
  r = run("judge --frame world --open-gap 0.05 --scene " + (dir / "scene").string() + " --grasp " + (dir / "air.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["success"], 0);
  EXPECT_EQ(j["anchored_nodes"], 0);
  EXPECT_DOUBLE_EQ(j["open_gap_m"].get<double>(), 0.05);
  EXPECT_NE(j["reason"].get<std::string>().find("empty grasp"), std::string::npos) << r.out;
  {
    std::ofstream g(dir / "bad.json");
    g << R"({"position": [0, 0], "orientation_xyzw": [0, 0, 0, 1]})";
  }
  r = run("judge --scene " + (dir / "scene").string() + " --grasp " + (dir / "bad.json").string());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.out.find("bad.json: position must be an array of 3 numbers"), std::string::npos) << r.out;
  r = run("judge --scene " + (dir / "nowhere").string() + " --grasp " + (dir / "air.json").string());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.out.find("nowhere"), std::string::npos) << r.out;
  EXPECT_EQ(run("judge --scene " + (dir / "scene").string()).code, 2);
  EXPECT_EQ(run("judge --validate --scenes 0").code, 2);
  r = run("judge --press -1 --validate");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--press needs a force in N above 0, got '-1'"), std::string::npos) << r.out;
  r = run("judge --depth 0.3 --validate");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--depth needs a distance in m from 0 to 0.2, got '0.3'"), std::string::npos) << r.out;
  r = run("judge --open-gap 0.01 --validate");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--open-gap needs a gap in m from 0.02 to 0.2, got '0.01'"), std::string::npos) << r.out;
}

namespace {
nlohmann::json without_times(nlohmann::json r) {
  r.erase("stage_ms");
  if (r.contains("outcome")) r["outcome"].erase("wall_s");
  return r;
}
std::vector<nlohmann::json> records(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir / "records")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<nlohmann::json> out;
  for (const auto& f : files) out.push_back(without_times(nlohmann::json::parse(std::ifstream(f))));
  return out;
}
}  // namespace

// A suite run in one go, and as two shards merged, gives the same records and figures; the
// records repeat across runs (the shards are separate processes that regenerate every scene).
TEST(Cli, SuiteShardsMergedEqualOneRun) {
  auto dir = temp_dir("suite");
  const std::string suite = std::string(CREASE_TEST_FIXTURES) + "/suites/tiny.yaml";
  auto r = run("bench --suite " + suite + " --jobs 2 --quiet --output " + (dir / "all").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("| bin | centroid |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Wilson 95%"), std::string::npos) << r.out;
  for (const char* f : {"summary.json", "summary.md", "success.png", "stages.png"}) EXPECT_TRUE(fs::exists(dir / "all" / f)) << f;
  ASSERT_EQ(run("bench --suite " + suite + " --shard 0/2 --quiet --output " + (dir / "s0").string()).code, 0);
  ASSERT_EQ(run("bench --suite " + suite + " --shard 1/2 --quiet --output " + (dir / "s1").string()).code, 0);
  r = run("bench merge " + (dir / "s0").string() + " --output " + (dir / "partial").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("a shard is missing"), std::string::npos) << r.out;
  r = run("bench merge " + (dir / "s0").string() + " " + (dir / "s1").string() + " --output " + (dir / "merged").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto a = nlohmann::json::parse(std::ifstream(dir / "all" / "summary.json"));
  const auto m = nlohmann::json::parse(std::ifstream(dir / "merged" / "summary.json"));
  EXPECT_EQ(a["results"], m["results"]);
  EXPECT_EQ(a["overall"], m["overall"]);
  EXPECT_EQ(a["records"], 4);
  const auto ra = records(dir / "all"), rm = records(dir / "merged");
  ASSERT_EQ(ra.size(), 4u);
  EXPECT_EQ(ra, rm);
  for (const auto& rec : ra) {
    EXPECT_TRUE(rec["seed"] == 9100 || rec["seed"] == 9101) << rec.dump();
    EXPECT_TRUE(rec["success"] == 0 || rec["success"] == 1) << rec.dump();
    if (rec.contains("outcome")) EXPECT_EQ(rec["outcome"]["scene"], "sim:bin:small_towel:default:" + std::to_string(rec["seed"].get<int>()));
  }
  r = run("bench merge " + (dir / "s0").string() + " " + (dir / "s0").string() + " --output " + (dir / "twice").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("in two shards"), std::string::npos) << r.out;
  // Usage and descriptor errors.
  EXPECT_EQ(run("bench --suite " + suite + " --shard 2/2").code, 2);
  EXPECT_EQ(run("bench --suite " + suite + " --jobs x").code, 2);
  r = run("bench --suite " + std::string(CREASE_TEST_FIXTURES) + "/suites/bad_key.yaml");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("bad_key.yaml:8:5"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("varaints"), std::string::npos) << r.out;
  r = run("bench --suite no_such_suite");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("known: "), std::string::npos) << r.out;
}

// Every bundled suite loads and checks all its variant descriptors (a shard that holds no scene
// runs none of them): a typo in a suite or a descriptor it names fails here, not an hour into a run.
TEST(Cli, EveryBundledSuiteLoadsWithItsVariants) {
  int suites = 0;
  for (const auto& e : fs::directory_iterator(fs::path(CREASE_SOURCE_DIR) / "pipelines/bench/suites")) {
    if (e.path().extension() != ".yaml") continue;
    ++suites;
    const auto dir = temp_dir("suite_" + e.path().stem().string());
    const auto r = run("bench --suite " + e.path().stem().string() + " --trials 1 --shard 999/1000 --quiet --output " + dir.string());
    EXPECT_EQ(r.code, 0) << e.path() << ": " << r.out;
    EXPECT_NE(r.out.find("(0 trials)"), std::string::npos) << r.out;
  }
  EXPECT_GE(suites, 2);
}

// The task-step variants that `crease task --pipeline pick=... / recover=...` swaps in for the
// experiments (b) and (c): each one validates, and every variant of the recovery suite has its
// executed twin (a variant missing here would silently drop out of the (c) table).
TEST(Cli, EveryTaskVariantValidates) {
  std::set<std::string> picks, recovers;
  for (const auto& e : fs::directory_iterator(fs::path(CREASE_SOURCE_DIR) / "pipelines/tasks/variants")) {
    if (e.path().extension() != ".yaml") continue;
    const auto r = run("validate " + e.path().string());
    EXPECT_EQ(r.code, 0) << e.path() << ": " << r.out;
    const std::string stem = e.path().stem().string();
    if (stem.rfind("pick_", 0) == 0) picks.insert(stem.substr(5));
    if (stem.rfind("recover_", 0) == 0) recovers.insert(stem.substr(8));
  }
  for (const char* v : {"paper", "highest_point", "centroid", "farthest_from_border", "no_von_mises", "no_convexity"}) {
    EXPECT_TRUE(picks.count(v)) << "no pipelines/tasks/variants/pick_" << v << ".yaml";
    EXPECT_TRUE(recovers.count(v)) << "no pipelines/tasks/variants/recover_" << v << ".yaml";
  }
  EXPECT_TRUE(recovers.count("nearest_to_camera"));
}

// Every bundled task descriptor (the loop, its cells and orderings, the bench tasks) checks with
// all its pipelines before any episode runs: a typo in a kept variant fails here, not an hour
// into a run. `--check` runs no episode, and a broken descriptor still fails it with its place.
TEST(Cli, EveryBundledTaskDescriptorChecks) {
  int tasks = 0;
  for (const char* dir : {"pipelines/tasks", "pipelines/bench/tasks"})
    for (const auto& e : fs::directory_iterator(fs::path(CREASE_SOURCE_DIR) / dir)) {
      if (e.path().extension() != ".yaml") continue;
      std::ifstream in(e.path());
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (text.find("\ntree:") == std::string::npos) continue;  // a pipeline descriptor (pick.yaml, recover.yaml)
      ++tasks;
      const auto out = temp_dir("task_check_" + e.path().stem().string());
      const auto r = run("task " + e.path().string() + " --check --output " + out.string());
      EXPECT_EQ(r.code, 0) << e.path() << ": " << r.out;
      EXPECT_NE(r.out.find("is valid"), std::string::npos) << r.out;
      EXPECT_FALSE(fs::exists(out / "summary.json")) << "--check ran episodes: " << e.path();
    }
  EXPECT_GE(tasks, 7);
  const auto r = run("task " + std::string(CREASE_TEST_FIXTURES) + "/tasks/bad_task.yaml --check");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("bad_task.yaml:8:28"), std::string::npos) << r.out;
}

// The paper's experiment (a) at its smallest: one scene per cloth kind for bin picking, two cloth
// kinds for recovery (its scenes cost ~10x more), every variant. (The larger runs' figures are in
// the issue notes; this checks the suite runs end to end and reports sane figures.)
TEST(Cli, GraspabilitySuiteRunsAtASmallSize) {
  auto dir = temp_dir("graspability");
  std::map<std::string, int> variants_per_task;
  for (const auto& [task, extra, scenes] : {std::tuple<std::string, std::string, int>{"bin", "", 5},
                                            std::tuple<std::string, std::string, int>{"recovery", " --clothes small_towel", 1}}) {
    auto r = run("bench --suite graspability --task " + task + extra + " --trials 1 --jobs 2 --quiet --output " + (dir / task).string());
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("| " + task + " | paper |"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(task == "bin" ? "0.70" : "0.82"), std::string::npos) << "the paper's figure beside ours";
    const auto s = nlohmann::json::parse(std::ifstream(dir / task / "summary.json"));
    for (const auto& e : s["results"]) {
      ++variants_per_task[e["task"].get<std::string>()];
      EXPECT_EQ(e["trials"].get<int>() + e["excluded_no_scene"].get<int>(), scenes) << e.dump();
      EXPECT_LE(e["successes"].get<int>(), e["trials"].get<int>());
      const double lo = e["wilson95"][0], hi = e["wilson95"][1];
      EXPECT_LE(lo, e["rate"].get<double>());
      EXPECT_GE(hi, e["rate"].get<double>());
    }
    // The paired table, recounted here from the records: against the first variant (paper).
    std::map<std::pair<std::string, int>, int> paper;
    const auto recs = records(dir / task);
    for (const auto& rec : recs)
      if (rec["variant"] == "paper" && !rec.contains("excluded")) paper[{rec["cloth"].get<std::string>(), rec["seed"].get<int>()}] = rec["success"].get<int>();
    ASSERT_EQ(s["paired"].size(), static_cast<std::size_t>(task == "bin" ? 6 : 7));
    for (const auto& e : s["paired"]) {
      EXPECT_EQ(e["reference"], "paper");
      int n = 0, paper_better = 0, variant_better = 0;
      for (const auto& rec : recs) {
        if (rec["variant"] != e["variant"] || rec.contains("excluded")) continue;
        const auto it = paper.find({rec["cloth"].get<std::string>(), rec["seed"].get<int>()});
        if (it == paper.end()) continue;
        ++n;
        paper_better += it->second == 1 && rec["success"] == 0;
        variant_better += it->second == 0 && rec["success"] == 1;
      }
      EXPECT_EQ(e["scenes"], n) << e.dump();
      EXPECT_EQ(e["reference_better"], paper_better) << e.dump();
      EXPECT_EQ(e["variant_better"], variant_better) << e.dump();
      EXPECT_GE(e["sign_test_p"].get<double>(), 0.0);
      EXPECT_LE(e["sign_test_p"].get<double>(), 1.0);
    }
    EXPECT_NE(r.out.find("Paired by scene, " + task + ", against `paper`"), std::string::npos) << r.out;
  }
  EXPECT_EQ(variants_per_task["bin"], 7);
  EXPECT_EQ(variants_per_task["recovery"], 8);
  EXPECT_NE(run("bench --suite graspability --clothes socks").code, 0);
}

TEST(Cli, APipelineWithoutASelectorDoesNotClaimAGrasp) {
  auto r = run("run " + pipeline("segment_only.yaml") + " --output " + temp_dir("segonly").string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("has no stage that outputs a grasp"), std::string::npos) << r.out;
}


TEST(Cli, CandidatesAreWhatTheSelectorChoseFrom) {
  const auto dir = temp_dir("candidates");
  auto r = run("run " + pipeline("bin_picking.yaml") + " --output " + dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = read_json(dir / "result.json");
  ASSERT_GE(j["candidates"].size(), 1u);
  bool grasp_among = false;
  for (const auto& c : j["candidates"]) {
    EXPECT_TRUE(c.contains("spline_id")) << c.dump();
    grasp_among |= c["position"] == j["grasp"]["position"];
  }
  EXPECT_TRUE(grasp_among) << "the chosen grasp is one of the candidates";
}


// What a user with another arm does: install crease, build a robot plugin against the installed
// package (tests/out_of_tree/panda, no crease source tree), and run the executed bin-picking
// pipeline with it. The planner and judge take the Panda's arm, gripper and lift from the plugin.
TEST(Cli, OutOfTreeRobotPluginRunsTheExecutedPipeline) {
  auto dir = temp_dir("out_of_tree");
  const fs::path prefix = dir / "prefix", build = dir / "panda";
  auto sh = [](const std::string& cmd) {
    FILE* p = popen((cmd + " 2>&1").c_str(), "r");
    std::string out;
    std::array<char, 4096> buf;
    while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
    const int status = pclose(p);
    return ::Run{WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
  };
  auto r = sh(CREASE_CMAKE " --install " CREASE_BUILD_DIR " --prefix " + prefix.string());
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_TRUE(fs::exists(prefix / "lib" / "cmake" / "crease" / "creaseConfig.cmake"));
  r = sh(CREASE_CMAKE " -S " CREASE_SOURCE_DIR "/tests/out_of_tree/panda -B " + build.string() +
         " -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=" + prefix.string());
  ASSERT_EQ(r.code, 0) << r.out;
  r = sh(CREASE_CMAKE " --build " + build.string());
  ASSERT_EQ(r.code, 0) << r.out;
  // The installed crease, with the new plugin's folder on the search path.
  const std::string crease = "CREASE_PLUGIN_PATH=" + (build / "plugins").string() + " " + (prefix / "bin" / "crease").string();
  r = sh(crease + " plugins");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("panda                    robot"), std::string::npos) << r.out;
  r = sh(crease + " describe panda");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("arm: panda arm, 7 joints (elbow: panda_joint4)"), std::string::npos) << r.out;
  // The executed descriptor of the installed share folder, with the Panda as its robot.
  const fs::path share = prefix / "share" / "crease" / "pipelines";
  {
    std::ofstream d(dir / "panda_bin_picking.yaml");
    d << "crease: 1\nname: panda_bin_picking\nrobot:\n  plugin: panda\nsensor:\n  plugin: picoflexx\n"
         "  params: {scene: bin, cloth: towel, seed: 1, frames: 1}\nstages:\n"
         "  - id: segment\n    plugin: bin\n    params: {bin_length: 0.54, bin_width: 0.42, bin_depth: 0.10}\n"
         "  - include: " << (share / "common" / "cues.yaml").string() << "\n    params:\n      entropy: {threshold: 0.65}\n"
         "  - include: " << (share / "common" / "wrinkle_grasps.yaml").string() << "\n"
         "  - id: select\n    plugin: highest_above_floor\n  - id: fallback\n    plugin: centroid\n    fallback_for: select\n"
         "  - id: execute\n    plugin: grasp_waypoints\n  - id: judge\n    plugin: grasp_judge\n";
  }
  r = sh(crease + " run " + (dir / "panda_bin_picking.yaml").string() + " --output " + (dir / "out").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = read_json(dir / "out" / "result.json");
  const auto& ex = j["reports"]["execute.execution"];
  EXPECT_EQ(ex["reachable"], 1) << ex.dump();
  EXPECT_LT(ex["grasp_position_error_m"].get<double>(), 0.002) << ex.dump();
  ASSERT_TRUE(j["reports"].contains("judge.outcome")) << j.dump();
  EXPECT_EQ(j["reports"]["judge.outcome"]["motion"], "planner tip path");
  EXPECT_DOUBLE_EQ(j["reports"]["judge.outcome"]["lift_height_m"].get<double>(), 0.3);  // the Panda's, not Baxter's
  std::ifstream csv(dir / "out" / "execute_trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("time_s,panda_joint1,", 0), 0u) << header;
}

// A task descriptor is read as strictly as a pipeline: each mistake with its place.
TEST(Cli, TaskDescriptorMistakesAreReportedWithTheirPlace) {
  const std::string bad = std::string(CREASE_TEST_FIXTURES) + "/tasks/bad_task.yaml";
  auto r = run("task " + bad);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("8 problems"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bad_task.yaml:8:28"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("expected 0.2-2.0 m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bad_task.yaml:14:12"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("unknown condition 'bin_emptied'; known: bin_empty, nothing_hangs, holding, slipped, door_slipped, gave_up (or several joined by ' or ')"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bad_task.yaml:18:11"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("unknown action; known: pick, load, recover"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("expected 0 to 0.36 m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bad_task.yaml:20:36"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("expected 0 to 0.3 m (the rise inside the drum)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bad_task.yaml:21:28"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("unknown load motion 'teleport'; known: planned, scripted"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bad_task.yaml:20:49"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("runs pipelines.pick_frim, which the task does not declare (declared: pick, pick_firm)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bad_task.yaml:11:3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pipelines.pick_firm is run by no node of the tree"), std::string::npos) << r.out;
  // --pipeline swaps a declared pipeline only: a misspelt name would silently run the default.
  const auto o = run("task " + pipeline("tasks/load_machine.yaml") + " --pipeline pick_x=" + pipeline("tasks/pick.yaml"));
  EXPECT_EQ(o.code, 2) << o.out;
  EXPECT_NE(o.out.find("the task declares no pipeline 'pick_x' (declared: pick, pick_firm, recover)"), std::string::npos) << o.out;
  // A saved door scene that is not there, and a recover step asked to give up beyond its range.
  const auto dir = temp_dir("bad_task_scene");
  std::ofstream(dir / "scene.yaml") << "crease: 1\nname: s\nworld:\n  machine: {scene: no_such_scene}\npipelines:\n  recover: "
                                    << pipeline("tasks/recover.yaml") << "\ntree:\n  repeat: {until: nothing_hangs or gave_up, max: 2, do: {recover: {give_up_within: 0.5, tries_per_spot: -1}}}\n";
  const auto sc = run("task " + (dir / "scene.yaml").string());
  EXPECT_EQ(sc.code, 2) << sc.out;
  EXPECT_NE(sc.out.find("scene.yaml:4:20"), std::string::npos) << sc.out;
  EXPECT_NE(sc.out.find("no saved scene (truth.json) in"), std::string::npos) << sc.out;
  EXPECT_NE(sc.out.find("scene.yaml:8:84: key 'give_up_within': expected 0 to 0.2 m (0: retry)"), std::string::npos) << sc.out;
  EXPECT_NE(sc.out.find("scene.yaml:8:105: key 'tries_per_spot': expected 0 to 100 grasps (0: no limit)"), std::string::npos) << sc.out;
  // A saved bin that is a door scene, with a list of clothes beside it, and a pick asked to avoid
  // slip spots beyond its range.
  const std::string door = std::string(CREASE_TEST_FIXTURES) + "/scenes/jeans_flat_on_the_panel";
  std::ofstream(dir / "bin.yaml") << "crease: 1\nname: b\nworld:\n  bin: {scene: " << door << ", clothes: [towel]}\npipelines:\n  pick: "
                                  << pipeline("tasks/pick.yaml") << "\ntree:\n  repeat: {until: bin_empty, max: 2, do: {pick: {avoid_slip_spots: 0.5}}}\n";
  const auto bs = run("task " + (dir / "bin.yaml").string());
  EXPECT_EQ(bs.code, 2) << bs.out;
  EXPECT_NE(bs.out.find("3 problems"), std::string::npos) << bs.out;
  EXPECT_NE(bs.out.find("is not a bin scene: its truth.json has no bin"), std::string::npos) << bs.out;
  EXPECT_NE(bs.out.find("a bin has a saved scene or a list of clothes, not both"), std::string::npos) << bs.out;
  EXPECT_NE(bs.out.find("bin.yaml:8:68: key 'avoid_slip_spots': expected 0 to 0.2 m (0: grasp there again)"), std::string::npos) << bs.out;
  EXPECT_EQ(run("task " + bad + " --episodes 0").code, 2);
  EXPECT_EQ(run("task " + pipeline("tasks/load_machine.yaml") + " --clothes sock").code, 2);
  EXPECT_EQ(run("task /no/such/task.yaml").code, 3);
}

// sheet_interior_oracle, the measuring selector that reads the simulator's truth, on known
// answers: a towel in the bin (seed 4) where crease's pick targets a node 1 cm from the sheet's
// edge; the oracle passes over it for a candidate 6 cm in or more, and the judge, grasping each,
// finds the plain pick pinching near the edge and the oracle's away from it. On seed 2 the
// pick's own target is 9 cm in and the oracle keeps it. On a cloud with no saved scene (a
// recording) it refuses, saying why.
TEST(Cli, TheSheetInteriorOraclePassesOverTargetsNearASheetsEdge) {
  const auto dir = temp_dir("oracle");
  for (const int seed : {4, 2}) {
    const auto sc = dir / ("scene_" + std::to_string(seed));
    ASSERT_EQ(run("sim --scene bin --cloth towel --seed " + std::to_string(seed) + " --output " + sc.string()).code, 0);
    const auto plain = dir / ("plain_" + std::to_string(seed)), oracle = dir / ("oracle_" + std::to_string(seed));
    ASSERT_EQ(run("run " + pipeline("tasks/pick.yaml") + " --input " + (sc / "cloud.pcd").string() + " --output " + plain.string()).code, 0);
    const auto o = run("run " + pipeline("tasks/variants/pick_oracle_interior.yaml") + " --input " + (sc / "cloud.pcd").string() + " --output " +
                       oracle.string());
    ASSERT_EQ(o.code, 0) << o.out;
    const auto p = read_json(plain / "result.json"), q = read_json(oracle / "result.json");
    const auto& choice = q["reports"]["oracle.choice"];
    ASSERT_TRUE(choice.is_object()) << q.dump();
    EXPECT_EQ(choice["found_interior"], 1) << choice.dump();
    EXPECT_GE(choice["from_edge_m"].get<double>(), 0.06 - 1e-9) << choice.dump();
    const double moved = (Eigen::Vector3d(q["grasp"]["position"][0], q["grasp"]["position"][1], q["grasp"]["position"][2]) -
                          Eigen::Vector3d(p["grasp"]["position"][0], p["grasp"]["position"][1], p["grasp"]["position"][2])).norm();
    if (seed == 2) {
      EXPECT_EQ(choice["rank_chosen"], 0) << choice.dump();
      EXPECT_LT(moved, 1e-6) << "a target already 6 cm in is kept";
      continue;
    }
    EXPECT_GT(choice["rank_chosen"].get<int>(), 0) << choice.dump();
    EXPECT_LT(choice["selector_from_edge_m"].get<double>(), 0.06) << "not the case this test poses: " << choice.dump();
    EXPECT_GT(moved, 0.01) << "the oracle kept the pick's target";
    double held[2];
    for (const int k : {0, 1}) {
      const auto j = run("judge --scene " + sc.string() + " --grasp " + ((k ? oracle : plain) / "result.json").string());
      ASSERT_EQ(j.code, 0) << j.out;
      const auto v = nlohmann::json::parse(j.out);
      ASSERT_TRUE(v["pinch_from_edge_m"].is_number()) << "the pads closed on nothing: " << j.out;
      held[k] = v["pinch_from_edge_m"].get<double>();
      std::printf("seed %d, %s: pinch %.0f mm from the edge, %s\n", seed, k ? "oracle" : "pick", 1e3 * held[k], v["reason"].get<std::string>().c_str());
    }
    EXPECT_LT(held[0], 0.06) << "the plain pick was to pinch near the edge";
    EXPECT_GE(held[1], 0.04) << "the oracle's grasp pinches near the edge after all";
  }
  const auto rec = dir / "recording";
  fs::create_directories(rec);
  fs::copy_file(dir / "scene_4" / "cloud.pcd", rec / "cloud.pcd");
  const auto r = run("run " + pipeline("tasks/variants/pick_oracle_interior.yaml") + " --input " + (rec / "cloud.pcd").string() + " --output " +
                     (dir / "rec_out").string());
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("no saved simulated scene (a recording?)"), std::string::npos) << r.out;
}

// cloth_outline_oracle, the measuring selector that puts first the candidates next to another
// cloth's visible region (what a colour camera telling the clothes apart would show), on known
// answers checked against the scene's own meshes, without the oracle's top-view grid: a towel
// over jeans (seed 2) where crease's target has no other cloth in sight within 2 cm, and the
// oracle's, at most 2 cm lower, has; seed 4, where crease's own target is already next to the
// jeans and is kept; a towel alone, where there is no outline and the choice is kept.
TEST(Cli, TheClothOutlineOraclePutsTargetsNextToAnotherClothFirst) {
  const auto dir = temp_dir("outline_oracle");
  // The scene's meshes (world frame) and the camera pose, read from the files `crease sim` wrote.
  struct Scene {
    std::vector<std::vector<Eigen::Vector3d>> cloths;
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  };
  auto load = [](const fs::path& sc) {
    Scene s;
    const auto t = read_json(sc / "truth.json");
    const auto& cam = t["camera_optical_frame_in_world"];
    s.X_WC.translation() = Eigen::Vector3d(cam["position"][0], cam["position"][1], cam["position"][2]);
    s.X_WC.linear() = Eigen::Quaterniond(cam["quaternion_xyzw"][3], cam["quaternion_xyzw"][0], cam["quaternion_xyzw"][1],
                                         cam["quaternion_xyzw"][2]).normalized().toRotationMatrix();
    for (const auto& c : t["cloths"]) {
      std::ifstream in(sc / c["mesh"].get<std::string>());
      std::string line;
      int n = 0;
      while (std::getline(in, line) && line != "end_header")
        if (line.rfind("element vertex ", 0) == 0) n = std::stoi(line.substr(15));
      std::vector<Eigen::Vector3d> v(static_cast<std::size_t>(n));
      for (auto& x : v) in >> x.x() >> x.y() >> x.z();
      s.cloths.push_back(std::move(v));
    }
    return s;
  };
  // The cloth seen from above at p: the one with the highest node within 1 cm across the floor.
  auto seen = [](const Scene& s, const Eigen::Vector3d& p) {
    int best = -1;
    double z = -1e9;
    for (std::size_t c = 0; c < s.cloths.size(); ++c)
      for (const auto& x : s.cloths[c])
        if ((x - p).head<2>().norm() < 0.01 && x.z() > z) z = x.z(), best = static_cast<int>(c);
    return best;
  };
  // Another cloth seen within r of p (sampled on a 5 mm grid).
  auto other_within = [&](const Scene& s, const Eigen::Vector3d& p, double r) {
    const int own = seen(s, p);
    for (double dx = -r; dx <= r + 1e-9; dx += 0.005)
      for (double dy = -r; dy <= r + 1e-9; dy += 0.005) {
        if (std::hypot(dx, dy) > r) continue;
        const int c = seen(s, p + Eigen::Vector3d(dx, dy, 0));
        if (c >= 0 && c != own) return true;
      }
    return false;
  };
  auto position = [](const nlohmann::json& r) {
    return Eigen::Vector3d(r["grasp"]["position"][0], r["grasp"]["position"][1], r["grasp"]["position"][2]);
  };
  for (const auto& [cloths, seed] : {std::pair<std::string, int>{"towel,jeans", 2}, {"towel,jeans", 4}, {"towel", 2}}) {
    const auto sc = dir / ("scene_" + std::to_string(seed) + "_" + std::to_string(cloths.size()));
    ASSERT_EQ(run("sim --scene bin --cloth " + cloths + " --seed " + std::to_string(seed) + " --output " + sc.string()).code, 0);
    const auto plain = sc / "plain", oracle = sc / "oracle";
    ASSERT_EQ(run("run " + pipeline("tasks/pick.yaml") + " --input " + (sc / "cloud.pcd").string() + " --output " + plain.string()).code, 0);
    const auto o = run("run " + pipeline("tasks/variants/pick_oracle_outline.yaml") + " --input " + (sc / "cloud.pcd").string() +
                       " --output " + oracle.string());
    ASSERT_EQ(o.code, 0) << o.out;
    const auto p = read_json(plain / "result.json"), q = read_json(oracle / "result.json");
    const auto& choice = q["reports"]["oracle.choice"];
    ASSERT_TRUE(choice.is_object()) << q.dump();
    const Scene s = load(sc);
    const Eigen::Vector3d mine = s.X_WC * position(p), its = s.X_WC * position(q);
    const double moved = (its - mine).norm();
    if (cloths == "towel") {
      EXPECT_EQ(choice["found_outline"], 0) << "one cloth has no outline against another: " << choice.dump();
      EXPECT_LT(moved, 1e-6);
      continue;
    }
    EXPECT_EQ(choice["found_outline"], 1) << choice.dump();
    EXPECT_LE(choice["outline_m"].get<double>(), 0.02) << choice.dump();
    EXPECT_TRUE(other_within(s, its, 0.03)) << "the meshes show no other cloth within 3 cm of the oracle's target";
    if (seed == 4) {
      EXPECT_EQ(choice["rank_chosen"], 0) << "crease's target is next to the jeans already: " << choice.dump();
      EXPECT_LT(moved, 1e-6);
      EXPECT_TRUE(other_within(s, mine, 0.03));
      continue;
    }
    EXPECT_GT(choice["rank_chosen"].get<int>(), 0) << choice.dump();
    EXPECT_GT(moved, 0.01) << "the oracle kept crease's target";
    EXPECT_FALSE(other_within(s, mine, 0.015)) << "not the case this test poses: crease's target is next to another cloth";
    EXPECT_GE(q["grasp"]["height_above_floor_m"].get<double>(), p["grasp"]["height_above_floor_m"].get<double>() - 0.02 - 1e-9);
  }
}

// Only a scene that cannot be generated excludes a seed (SceneUnavailableError). A door step
// whose robot description is not there is a broken set-up: the run stops and names the path, and
// no seed is quietly counted as "excluded: no scene" (the episode loads it before its first step).
TEST(Cli, ATaskWhoseRobotCannotBeFoundStopsInsteadOfExcludingItsSeeds) {
  const auto dir = temp_dir("task_no_robot");
  std::ofstream(dir / "recover.yaml") << "crease: 1\nname: r\ndescription: a door step with no robot description\nrobot:\n  plugin: baxter\n"
                                         "  params: {description: /no/such/robot.yaml}\nsensor:\n  plugin: picoflexx\n"
                                         "  params: {scene: drum, cloth: small_towel, seed: 1, frames: 1}\nstages:\n"
                                         "  - id: segment\n    plugin: drum_registration\n    params: {model: sim_machine}\n"
                                         "  - id: select\n    plugin: highest_point\n  - id: execute\n    plugin: grasp_waypoints\n"
                                         "    params: {task: recovery}\n";
  std::ofstream(dir / "task.yaml") << "crease: 1\nname: t\nworld:\n  bin: {clothes: [small_towel]}\n  machine: {}\n  seed: 1\n"
                                      "pipelines:\n  pick: " << pipeline("tasks/pick.yaml") << "\n  recover: recover.yaml\n"
                                      "tree:\n  sequence: [pick, load, recover]\n";
  const auto r = run("task " + (dir / "task.yaml").string() + " --output " + (dir / "out").string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("/no/such/robot.yaml"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("excluded"), std::string::npos) << r.out;
}

// The loading loop end to end on one cloth: pick until it is out, load it, look at the door and
// push in what hangs. The episode's figures add up, and each step's scene and result are kept.
TEST(Cli, LoadingLoopRunsAnEpisodeAndItsFiguresAddUp) {
  const auto dir = temp_dir("loop");
  auto r = run("task " + pipeline("tasks/load_machine.yaml") + " --clothes small_towel --seed 3 --quiet --output " + dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto e = read_json(dir / "episode_3" / "episode.json");
  ASSERT_GE(e["steps"].size(), 1u) << e.dump();
  EXPECT_EQ(e["steps"][0]["action"], "pick");
  int picks_ok = 0, loads = 0, recovers = 0, near_edge = 0, farther = 0;
  for (const auto& s : e["steps"]) {
    if (s["action"] == "pick") {
      if (s["status"] != "bin_empty") EXPECT_TRUE(fs::exists(dir / "episode_3" / s["folder"].get<std::string>() / "result.json")) << s.dump();
      picks_ok += s["outcome"] == "single" || s["outcome"] == "multi";
      if (s["status"] == "grasped") {
        // Where on its sheet the pinch held: a distance on the small towel, or null for an empty grasp.
        const auto& at = s["judge"]["pinch_from_edge_m"];
        if (s["judge"]["anchored_nodes"].get<int>() > 0) {
          ASSERT_TRUE(at.is_number()) << s.dump();
          EXPECT_GE(at.get<double>(), 0.0);
          EXPECT_LE(at.get<double>(), 0.15 + 1e-9);
          (at.get<double>() < 0.06 ? near_edge : farther) += 1;
        } else {
          EXPECT_TRUE(at.is_null()) << s.dump();
        }
      }
    }
    if (s["action"] == "load") {
      ++loads;
      EXPECT_EQ(s["status"], "released") << s.dump();
      // Where the bin grasp held the small towel (0.3 x 0.3 m) on its flat sheet.
      ASSERT_EQ(s["loads"].size(), 1u) << s.dump();
      const auto& l = s["loads"][0];
      EXPECT_EQ(l["cloth"], "small_towel");
      ASSERT_GE(l["held_node"].get<int>(), 0) << "the pick knows which node it pinched: " << s.dump();
      EXPECT_GE(l["hold_from_edge_m"].get<double>(), 0.0);
      EXPECT_LE(l["hold_from_edge_m"].get<double>(), 0.15 + 1e-9);
      EXPECT_GE(l["hold_farthest_corner_m"].get<double>(), std::hypot(0.15, 0.15) - 1e-9);
      EXPECT_LE(l["hold_farthest_corner_m"].get<double>(), std::hypot(0.3, 0.3) + 1e-9);
      EXPECT_GE(l["inside"].get<double>() + l["hanging"].get<double>(), 0.0);
      // The load is the Baxter's own motion from the door pose, tracked as far as it reaches.
      const auto& a = l["arm"];
      EXPECT_EQ(a["motion"], "planned") << a.dump();
      const double asked = a["depth_asked_m"].get<double>(), planned = a["depth_planned_m"].get<double>();
      const double reached = a["depth_reached_m"].get<double>();
      EXPECT_GT(reached, 0.05) << "the hand goes into the drum: " << a.dump();
      EXPECT_LE(planned, asked + 1e-9) << a.dump();
      EXPECT_LE(a["feed_planned_m"].get<double>(), a["feed_asked_m"].get<double>() + 1e-9) << a.dump();
      bool in_reached = false;
      for (const auto& w : a["waypoints"])
        if (w["name"] == "in") in_reached = w["reached"].get<bool>();
      if (in_reached) EXPECT_NEAR(reached, planned, 0.005) << "the tips got as deep as planned: " << a.dump();
      // A load the planner found keeps the forearm clear of the door ring's bore.
      if (a["found"].get<bool>()) EXPECT_GE(a["arm_ring_clearance_m"].get<double>(), 0.0) << a.dump();
    }
    recovers += s["action"] == "recover";
  }
  EXPECT_EQ(loads, picks_ok) << "every cloth out of the bin is loaded";
  if (loads > 0) EXPECT_GE(recovers, 1) << "the door is looked at after a load";
  EXPECT_EQ(e["loaded"].get<int>() + e["left_in_bin"].get<int>() + static_cast<int>(e["dropped"].size()), 1) << e.dump();
  EXPECT_EQ(e["bin_grasps"].get<int>() + e["recovery_grasps"].get<int>(), e["grasps"].get<int>());
  EXPECT_EQ(e["nodes_in_machine_solid"].get<int>(), 0) << "no cloth leaked into the simulated machine's panel or cabinet";
  EXPECT_TRUE(fs::exists(dir / "episode_3" / "episode.png"));
  const auto s = read_json(dir / "summary.json");
  EXPECT_EQ(s["episodes"], 1);
  EXPECT_EQ(s["results"].size(), 1u);
  EXPECT_EQ(s["planned_loads"].get<int>(), loads) << "one planned load per cloth loaded";
  if (loads > 0) EXPECT_GT(s["mean_load_depth_reached_m"].get<double>(), 0.05);
  EXPECT_EQ(s["sheet_places"]["near_edge"]["picks"].get<int>(), near_edge) << s["sheet_places"].dump();
  EXPECT_EQ(s["sheet_places"]["farther"]["picks"].get<int>(), farther) << s["sheet_places"].dump();
  EXPECT_EQ(s["sheet_places"]["near_edge"]["loads"].get<int>() + s["sheet_places"]["farther"]["loads"].get<int>(), loads);
  std::ifstream md(dir / "summary.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("5.2 grasps"), std::string::npos) << "the paper's figure beside ours";
  if (near_edge + farther > 0) EXPECT_NE(text.find("Where the bin picks pinch their sheets"), std::string::npos) << text;
}

// The tree's `slipped` condition and a pick naming another pipeline: on this bin (a towel under
// jeans, seed 2) the second pick slips on the flat towel; the pick after it, and only that one,
// runs `pick_firm` (pressing 5 N, as its planner reports) on the view the plain pick would see.
TEST(Cli, LoadingLoopPicksFirmerRightAfterASlip) {
  const auto dir = temp_dir("retry_after_slip");
  const std::string task = std::string(CREASE_TEST_FIXTURES) + "/tasks/retry_after_slip.yaml";
  auto r = run("task " + task + " --quiet --output " + dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto e = read_json(dir / "episode_2" / "episode.json");
  int slips = 0, firm = 0;
  bool after_slip = false;
  for (const auto& s : e["steps"]) {
    if (s["action"] != "pick") continue;
    EXPECT_EQ(s["pipeline"], after_slip ? "pick_firm" : "pick") << s.dump();
    if (s["status"] == "grasped") {
      const auto res = read_json(dir / "episode_2" / s["folder"].get<std::string>() / "result.json");
      EXPECT_DOUBLE_EQ(res["reports"]["execute.execution"]["press_force_N"].get<double>(), after_slip ? 5.0 : 2.0) << s.dump();
      firm += after_slip;
    }
    after_slip = s["outcome"] == "slipped";
    slips += after_slip;
  }
  ASSERT_GE(slips, 1) << "the fixture's bin no longer slips a pick (the world changed): choose another seed\n" << e.dump();
  EXPECT_GE(firm, 1) << e.dump();
  EXPECT_EQ(e["left_in_bin"], 0) << e.dump();
}

// `{pick: {avoid_slip_spots: M}}` and `world: {bin: {scene: DIR}}`: seed 415's jeans, saved by the
// loop where its firm picks slipped four times running within 11 mm. On seed 3 the first two
// picks (10 N) slip 4 mm apart: that is a spot, and the third pick, told of it, aims 3 cm or more
// from it and lifts. The same tree with 0 (not told) aims the third pick at the spot again, on
// the same views. A pick pipeline whose selectors cannot take the spots is refused before the
// first episode, at the key's line and column.
TEST(Cli, APickAvoidsTheSpotWhereTwoPicksSlipped) {
  const std::string task = std::string(CREASE_TEST_FIXTURES) + "/tasks/avoid_slip_spots.yaml";
  struct Pick {
    std::string outcome;
    int avoided = 0;
    Eigen::Vector3d at;  // camera frame (the saved bin's camera does not move)
  };
  auto picks = [&](const std::string& name, const std::string& file) {
    const auto dir = temp_dir(name);
    auto r = run("task " + file + " --quiet --output " + dir.string());
    EXPECT_EQ(r.code, 0) << r.out;
    std::vector<Pick> out;
    const auto e = read_json(dir / "episode_3" / "episode.json");
    for (const auto& s : e["steps"]) {
      if (s["action"] != "pick" || s["status"] != "grasped") continue;
      const auto g = read_json(dir / "episode_3" / s["folder"].get<std::string>() / "result.json")["grasp"]["position"];
      out.push_back({s["outcome"].get<std::string>(), s.value("avoided_slip_spots", 0), {g[0].get<double>(), g[1].get<double>(), g[2].get<double>()}});
    }
    return out;
  };
  const auto told = picks("avoid_slip_spots", task);
  ASSERT_GE(told.size(), 3u);
  ASSERT_TRUE(told[0].outcome == "slipped" && told[1].outcome == "slipped" && (told[0].at - told[1].at).norm() < 0.03)
      << "the fixture's first two picks no longer slip at one spot (the world changed): choose another seed";
  EXPECT_EQ(told[0].avoided + told[1].avoided, 0) << "no spot before two slips";
  EXPECT_EQ(told[2].avoided, 1);
  EXPECT_GE((told[2].at - told[1].at).norm(), 0.03);
  EXPECT_NE(told[2].outcome, "slipped");

  std::string text;
  {
    std::ifstream f(task);
    text.assign((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  }
  // The variants are written elsewhere, so their relative paths are made absolute (same lines).
  auto absolute = [&](std::string t) {
    for (const auto& [rel, abs] : {std::pair<std::string, std::string>{"../scenes/", std::string(CREASE_TEST_FIXTURES) + "/scenes/"},
                                   {"../../../pipelines/", pipeline("")}})
      for (auto k = t.find(rel); k != std::string::npos; k = t.find(rel)) t.replace(k, rel.size(), abs);
    return t;
  };
  text = absolute(text);
  const fs::path untold_file = temp_dir("avoid_slip_spots_variant") / "avoid_slip_spots.yaml";
  const auto at = text.find("avoid_slip_spots: 0.03");
  ASSERT_NE(at, std::string::npos);
  std::string off = text;
  off.replace(at, std::string("avoid_slip_spots: 0.03").size(), "avoid_slip_spots: 0");
  std::ofstream(untold_file) << off;
  const auto untold = picks("avoid_slip_spots_off", untold_file.string());
  ASSERT_GE(untold.size(), 3u);
  EXPECT_LT((untold[0].at - told[0].at).norm(), 1e-9) << "the same views, the same first picks";
  EXPECT_LT((untold[1].at - told[1].at).norm(), 1e-9);
  EXPECT_EQ(untold[2].avoided, 0);
  EXPECT_LT((untold[2].at - untold[1].at).norm(), 0.03) << "not told, the third pick aims at the spot again";

  // A pick pipeline with no selector that takes avoid_points: said before the first episode.
  std::string wrong = text;
  wrong.replace(wrong.find("variants/pick_press10.yaml"), std::string("variants/pick_press10.yaml").size(), "variants/pick_centroid.yaml");
  std::ofstream(untold_file) << wrong;
  const auto r = run("task " + untold_file.string() + " --check");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(":18:37: key 'avoid_slip_spots': the pick runs pipelines.pick"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("its selectors: select (centroid)"), std::string::npos) << r.out;
}

// `crease task compare` on runs with a known answer: four paired seeds, the variant takes fewer
// grasps on three and the same on one (sign test p = 2 / 2^3 = 0.25), a seed only the variant ran
// is left out and named, and runs of other clothes or without a summary are refused.
TEST(Cli, TaskComparePairsRunsSeedBySeed) {
  const auto dir = temp_dir("task_compare");
  auto episode = [](int seed, int bin, int rec, bool complete, int slips, int misses) {
    nlohmann::json f = nlohmann::json::object();
    if (slips) f["pick: slipped"] = slips;
    if (misses) f["recover: empty_grasp"] = misses;
    return nlohmann::json{{"seed", seed}, {"grasps", bin + rec}, {"bin_grasps", bin}, {"recovery_grasps", rec}, {"complete", complete},
                          {"failures", f}, {"on_floor", complete ? 0 : 1}, {"hanging_out", 0}, {"left_in_bin", 0},
                          {"dropped", nlohmann::json::array()}};
  };
  auto write = [&](const std::string& name, const std::vector<nlohmann::json>& eps, const std::string& cloth) {
    fs::create_directories(dir / name);
    std::ofstream(dir / name / "summary.json") << nlohmann::json{{"task", "load_machine"}, {"clothes", {cloth, "jeans"}}, {"results", eps}}.dump();
    return (dir / name).string();
  };
  const auto base = write("base", {episode(1, 5, 1, true, 2, 1), episode(2, 5, 0, true, 1, 0), episode(3, 6, 1, false, 3, 0), episode(4, 4, 0, true, 0, 0)}, "towel");
  auto gave_up = episode(2, 4, 0, true, 0, 0);  // a door step that gave up grasped nothing: not a door miss
  gave_up["failures"]["recover: gave_up"] = 1;
  // Where the variant's picks on seed 3 pinched: one 2 cm from a sheet's edge (it slipped), one
  // 10 cm in, and an empty grasp (nowhere); the base's episodes carry no steps (runs from before).
  auto placed = episode(3, 5, 1, true, 1, 1);
  placed["steps"] = {{{"action", "pick"}, {"outcome", "slipped"}, {"judge", {{"pinch_from_edge_m", 0.02}}}},
                     {{"action", "pick"}, {"outcome", "single"}, {"judge", {{"pinch_from_edge_m", 0.10}}}},
                     {{"action", "pick"}, {"outcome", "empty_grasp"}, {"judge", {{"pinch_from_edge_m", nullptr}}}}};
  const auto variant = write("variant", {episode(1, 4, 0, true, 0, 0), gave_up, placed,
                                         episode(4, 4, 0, true, 0, 0), episode(5, 9, 0, true, 5, 0)}, "towel");
  auto r = run("task compare " + base + " " + variant + " --output " + (dir / "out").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("2 runs paired on 4 seeds (1-4)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| 1 | yes, 6 (5 + 1), 2 slips, 1 door miss | yes, 4 (4 + 0) |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| 3 | no (1 on the floor), 7 (6 + 1), 3 slips | yes, 6 (5 + 1), 1 slip, 1 door miss |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 / 1 / 0 (p = 0.25)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| 2 | yes, 5 (5 + 0), 1 slip | yes, 4 (4 + 0), gave up 1x |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Left out (not in every run): seeds 5."), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| 1 | - | (base) |"), std::string::npos) << "the base's picks have no sheet places\n" << r.out;
  EXPECT_NE(r.out.find("| 1/2 (1 slipped) | 3 / 1 / 0"), std::string::npos) << r.out;
  const auto j = read_json(dir / "out" / "compare.json");
  EXPECT_EQ(j["runs"][1]["sheet_places"]["near_edge"]["picks"], 1);
  EXPECT_EQ(j["runs"][1]["sheet_places"]["farther"]["picks"], 1);
  EXPECT_EQ(j["runs"][1]["sheet_places"]["near_edge"]["slipped"], 1);
  EXPECT_DOUBLE_EQ(j["runs"][0]["mean_grasps"].get<double>(), 22.0 / 4);
  EXPECT_DOUBLE_EQ(j["runs"][1]["mean_grasps"].get<double>(), 18.0 / 4);
  EXPECT_EQ(j["runs"][0]["complete"], 3);
  EXPECT_EQ(j["runs"][1]["slips"], 1);
  EXPECT_EQ(j["runs"][1]["door_misses"], 1);
  EXPECT_NEAR(j["runs"][1]["sign_test_p"].get<double>(), 0.25, 1e-12);
  EXPECT_TRUE(fs::exists(dir / "out" / "compare.png"));
  const auto other = write("other", {episode(1, 4, 0, true, 0, 0)}, "shirt");
  auto o = run("task compare " + base + " " + other);
  EXPECT_EQ(o.code, 3) << o.out;
  EXPECT_NE(o.out.find("ran other clothes"), std::string::npos) << o.out;
  o = run("task compare " + base + " " + (dir / "nothing").string());
  EXPECT_EQ(o.code, 3) << o.out;
  EXPECT_NE(o.out.find("has no summary.json"), std::string::npos) << o.out;
  EXPECT_EQ(run("task compare " + base).code, 2);
}

// Suite (b) at a small size (one cloth, for CI time), crease's pipeline and a region baseline on
// the same bin: the cloth is either out or still counted in the bin, and the figures add up.
TEST(Cli, EmptyBinSuiteAtASmallSize) {
  const auto dir = temp_dir("empty_bin");
  const std::string suite = pipeline("bench/tasks/empty_bin.yaml");
  for (const std::string& variant : {std::string(), " --pipeline pick=" + pipeline("tasks/variants/pick_centroid.yaml")}) {
    const fs::path out = dir / (variant.empty() ? "crease" : "centroid");
    auto r = run("task " + suite + " --clothes small_towel --seed 5 --quiet" + variant + " --output " + out.string());
    ASSERT_EQ(r.code, 0) << r.out;
    const auto e = read_json(out / "episode_5" / "episode.json");
    EXPECT_EQ(e["loaded"].get<int>() + e["left_in_bin"].get<int>() + static_cast<int>(e["dropped"].size()), 1) << e.dump();
    EXPECT_EQ(e["single_picks"].get<int>() + 2 * e["multi_picks"].get<int>(), e["loaded"].get<int>()) << e.dump();
    EXPECT_GE(e["bin_attempts"].get<int>(), e["bin_grasps"].get<int>());
  }
}

// `crease task --jobs` and `--shard I/N` + `merge`: the figures of one run, whatever the split.
TEST(Cli, TaskJobsAndMergedShardsGiveTheFiguresOfOneRun) {
  const auto dir = temp_dir("task_shards");
  const std::string task = "task " + pipeline("bench/tasks/empty_bin.yaml") + " --clothes small_towel --seed 1 --episodes 3 --quiet";
  auto r = run(task + " --jobs 2 --output " + (dir / "jobs").string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* shard : {"0/2", "1/2"}) {
    r = run(task + " --shard " + shard + " --output " + (dir / ("shard" + std::string(1, shard[0]))).string());
    ASSERT_EQ(r.code, 0) << r.out;
  }
  EXPECT_TRUE(fs::exists(dir / "shard0" / "episode_3")) << "shard 0/2 runs seeds 1 and 3";
  EXPECT_FALSE(fs::exists(dir / "shard0" / "episode_2"));
  r = run("task merge --quiet --output " + (dir / "merged").string() + " " + (dir / "shard1").string() + " " + (dir / "shard0").string());
  ASSERT_EQ(r.code, 0) << r.out;
  // Wall times differ from run to run; every other figure must not.
  auto figures = [](nlohmann::json j) {
    for (auto& e : j["results"]) e.erase("wall_s");
    return j;
  };
  const auto one = figures(read_json(dir / "jobs" / "summary.json")), merged = figures(read_json(dir / "merged" / "summary.json"));
  EXPECT_EQ(one["results"].size(), 3u);
  EXPECT_EQ(one, merged) << one.dump(1) << "\n---\n" << merged.dump(1);
  // A seed in two shards, or a bad shard, is refused.
  r = run("task merge --quiet --output " + (dir / "twice").string() + " " + (dir / "shard0").string() + " " + (dir / "shard0").string());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.out.find("seed 1 is in two shards"), std::string::npos) << r.out;
  r = run(task + " --shard 2/2 --output " + (dir / "bad").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--shard needs I/N with 0 <= I < N, got '2/2'"), std::string::npos) << r.out;
}

// Suite (c) at a small size: a hanging small towel, at most two pushes (the suite allows six).
// Every step is a look at the door; the episode is complete exactly when nothing hangs out.
// In a cell with the machine 0.40 m ahead of the door camera the door registration sees too
// little of the front under the opening and asks to look again, lower: the arm moves the camera
// (the task's camera), the door step looks from there and finds the empty machine empty. A file
// source could not move, and the step would end `look_again` from the same view.
TEST(Cli, TheArmMovesTheCameraWhenTheDoorStepAsksToLookAgain) {
  const auto dir = temp_dir("look_near");
  const auto e = fixture_episode("look_at_empty_door_near", dir, 1);
  ASSERT_FALSE(e.is_null());
  ASSERT_EQ(e["steps"].size(), 1u) << e.dump();
  const auto& s = e["steps"][0];
  EXPECT_EQ(s["status"], "nothing_to_recover") << s.dump();
  ASSERT_TRUE(s.contains("looks")) << s.dump();
  EXPECT_GE(s["looks"].get<int>(), 1);
  EXPECT_FALSE(s.contains("look_refused")) << s.dump();
  // The look's view is saved beside the first, its camera pitched further down about the same
  // optical centre (the request's rotation), as the arm put it.
  const auto scene = dir / "episode_1" / s["folder"].get<std::string>() / "scene";
  ASSERT_TRUE(fs::exists(scene / "look1" / "cloud.pcd"));
  auto camera = [](const fs::path& truth) {
    const auto c = read_json(truth)["camera_optical_frame_in_world"];
    const auto& q = c["quaternion_xyzw"];
    const Eigen::Quaterniond R(q[3].get<double>(), q[0].get<double>(), q[1].get<double>(), q[2].get<double>());
    const Eigen::Vector3d position(c["position"][0].get<double>(), c["position"][1].get<double>(), c["position"][2].get<double>());
    const Eigen::Vector3d axis = R.toRotationMatrix().col(2);
    return std::make_pair(position, axis);
  };
  const auto [c0, z0] = camera(scene / "truth.json");
  const auto [c1, z1] = camera(scene / "look1" / "truth.json");
  EXPECT_LT((c1 - c0).norm(), 1e-6) << "a look turns the camera about its optical centre";
  const double down0 = std::asin(-z0.z()) * 180 / M_PI, down1 = std::asin(-z1.z()) * 180 / M_PI;
  EXPECT_GT(down1, down0 + 2.0) << down0 << " -> " << down1 << " deg down";
  EXPECT_LT(down1, down0 + 31.0);
}

// A door grasp of the fallback (no wrinkle to pinch) that closed on nothing is not tried again at
// the same place: the next look's target lies there, and the step gives up, ending the door's
// repeat (`until: nothing_hangs or gave_up`). With `give_up_within: 0` the step grasps again.
TEST(Cli, DoorStepGivesUpWhereAFallbackGraspClosedOnNothing) {
  const auto dir = temp_dir("door_gives_up");
  const std::string task = std::string(CREASE_TEST_FIXTURES) + "/tasks/door_gives_up.yaml";
  auto r = run("task " + task + " --quiet --output " + (dir / "gives_up").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto e = read_json(dir / "gives_up" / "episode_374" / "episode.json");
  ASSERT_EQ(e["steps"].size(), 2u) << e.dump();
  EXPECT_EQ(e["steps"][0]["outcome"], "empty_grasp") << e["steps"][0].dump();
  EXPECT_EQ(e["steps"][1]["status"], "gave_up") << e["steps"][1].dump();
  EXPECT_NE(e["steps"][1]["detail"].get<std::string>().find("from step 1's, whose jaws closed on nothing"), std::string::npos);
  EXPECT_EQ(e["recovery_grasps"], 1);
  EXPECT_EQ(e["failures"]["recover: gave_up"], 1) << e["failures"].dump();
  EXPECT_EQ(e["hanging_out"], 1) << "the jeans stay out: giving up saves grasps, it does not push them in";
  EXPECT_EQ(e["clothes"], nlohmann::json::array({"jeans"}));
  // The saved scene's camera is kept: the step's view is the fixture's.
  const auto saved = read_json(fs::path(CREASE_TEST_FIXTURES) / "scenes" / "jeans_flat_on_the_panel" / "truth.json");
  const auto view = read_json(dir / "gives_up" / "episode_374" / "step_01_recover" / "scene" / "truth.json");
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(view["camera_optical_frame_in_world"]["position"][k].get<double>(),
                saved["camera_optical_frame_in_world"]["position"][k].get<double>(), 1e-9);

  // Without it, the same flat jeans take every grasp the repeat allows, and none pushes them in.
  const auto retry = dir / "door_retries.yaml";
  ASSERT_TRUE(fixture_task_edited(task, "do: recover", "do: {recover: {give_up_within: 0}}", retry));
  r = run("task " + retry.string() + " --quiet --output " + (dir / "retries").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto f = read_json(dir / "retries" / "episode_374" / "episode.json");
  EXPECT_EQ(f["recovery_grasps"], 3) << f.dump();
  EXPECT_EQ(f["hanging_out"], 1) << f.dump();
  // Two close on nothing; on the carved model (session 32) one pinches an edge of the jeans that
  // slips out (before it, all three were empty).
  EXPECT_GE(f["failures"]["recover: empty_grasp"].get<int>(), 2) << f["failures"].dump();
}

// A spot gets `tries_per_spot` door grasps (the loop's tree: 3), whatever they did: a flap in the
// ring's bore with the drum full behind it slips out of every pinch (never an empty grasp, so the
// rule above does not end the repeat), and each look's target lies where the last grasp went. With
// one try the step gives up after the first grasp; with two, after the second; the flap stays in
// the bore, which is not hanging out (the door's glass bowl pushes it in as the door closes).
TEST(Cli, DoorStepGivesUpWhereItsTriesPerSpotWent) {
  const auto dir = temp_dir("door_tries");
  const std::string task = std::string(CREASE_TEST_FIXTURES) + "/tasks/door_tries_per_spot.yaml";
  auto r = run("task " + task + " --quiet --output " + (dir / "one").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto e = read_json(dir / "one" / "episode_423" / "episode.json");
  ASSERT_EQ(e["steps"].size(), 2u) << e.dump();
  EXPECT_EQ(e["steps"][0]["outcome"], "not_pushed_in") << e["steps"][0].dump();
  EXPECT_GT(e["steps"][0]["judge"]["anchored_nodes"].get<int>(), 0) << "the jaws held cloth: not the empty-grasp rule";
  EXPECT_EQ(e["steps"][1]["status"], "gave_up") << e["steps"][1].dump();
  EXPECT_NE(e["steps"][1]["detail"].get<std::string>().find("within 30 mm of 1 door grasps of this episode (steps 1)"), std::string::npos)
      << e["steps"][1]["detail"];
  EXPECT_EQ(e["recovery_grasps"], 1);
  EXPECT_EQ(e["failures"]["recover: gave_up"], 1) << e["failures"].dump();
  EXPECT_EQ(e["hanging_out"], 0) << "the flap lies in the bore, not over the lip";

  const auto two = dir / "door_tries_two.yaml";
  ASSERT_TRUE(fixture_task_edited(task, "tries_per_spot: 1", "tries_per_spot: 2", two));
  r = run("task " + two.string() + " --quiet --output " + (dir / "two").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto f = read_json(dir / "two" / "episode_423" / "episode.json");
  ASSERT_EQ(f["steps"].size(), 3u) << f.dump();
  EXPECT_EQ(f["steps"][1]["outcome"], "not_pushed_in") << f["steps"][1].dump();
  EXPECT_EQ(f["steps"][2]["status"], "gave_up") << f["steps"][2].dump();
  EXPECT_NE(f["steps"][2]["detail"].get<std::string>().find("of 2 door grasps of this episode (steps 1, 2)"), std::string::npos)
      << f["steps"][2]["detail"];
  EXPECT_EQ(f["recovery_grasps"], 2);
}

// `door_slipped`: the door step after a pinch that slipped runs the descriptor's firm door
// pipeline (10 N before the jaws close, not 5 N). The mechanism, not its worth: on these jeans the
// 10 N pinch slips too (the loop's figures are in docs/09). The scene is seed 374's jeans flat on
// the panel (tests/fixtures/tasks/door_firm_after_a_slip.yaml says why it moved).
TEST(Cli, ADoorPinchThatSlippedIsRetriedPressingHarder) {
  const auto dir = temp_dir("door_firm");
  const auto e = fixture_episode("door_firm_after_a_slip", dir, 374);
  ASSERT_FALSE(e.is_null());
  ASSERT_EQ(e["steps"].size(), 2u) << e.dump();
  const auto& first = e["steps"][0];
  EXPECT_EQ(first["pipeline"], "recover") << first.dump();
  EXPECT_EQ(first["outcome"], "not_pushed_in") << first.dump();
  EXPECT_TRUE(first["judge"]["slipped"].get<bool>()) << first.dump();
  const auto& second = e["steps"][1];
  EXPECT_EQ(second["pipeline"], "recover_firm") << second.dump();
  EXPECT_EQ(second["status"], "grasped") << second.dump();
  auto press = [&](const nlohmann::json& step) {
    return read_json(dir / "episode_374" / step["folder"].get<std::string>() / "result.json")["reports"]["execute.execution"]["press_force_N"].get<double>();
  };
  EXPECT_DOUBLE_EQ(press(first), 5.0);
  EXPECT_DOUBLE_EQ(press(second), 10.0);
}

TEST(Cli, InsertHangingSuiteAtASmallSize) {
  const auto dir = temp_dir("insert_hanging");
  auto r = run("task " + std::string(CREASE_TEST_FIXTURES) + "/tasks/insert_hanging_small.yaml --quiet --output " + dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto e = read_json(dir / "episode_1" / "episode.json");
  ASSERT_GE(e["steps"].size(), 1u);
  EXPECT_LE(e["steps"].size(), 2u);
  for (const auto& s : e["steps"]) EXPECT_EQ(s["action"], "recover") << s.dump();
  EXPECT_EQ(e["bin_grasps"], 0);
  EXPECT_LE(e["recovery_grasps"].get<int>(), 2);
  EXPECT_EQ(e["complete"].get<bool>(),
            e["hanging_out"].get<int>() == 0 && e["on_floor"].get<int>() == 0 && e["nodes_in_machine_solid"].get<int>() == 0)
      << e.dump();
  EXPECT_EQ(e["clothes"].size(), 1u);
  // The door is seen from the robot's door observation pose (camera 15 deg down), the machine
  // standing 0.56 m ahead with its opening 4 cm below the camera, within the 2 cm / 3 deg
  // placement error: not from the +-10 cm, +-15 deg poses the registration is tested on.
  const auto t = read_json(dir / "episode_1" / e["steps"][0]["folder"].get<std::string>() / "scene" / "truth.json");
  const auto& cam = t["camera_optical_frame_in_world"];
  const Eigen::Vector3d c(cam["position"][0].get<double>(), cam["position"][1].get<double>(), cam["position"][2].get<double>());
  const auto& q = cam["quaternion_xyzw"];
  const Eigen::Quaterniond R(q[3].get<double>(), q[0].get<double>(), q[1].get<double>(), q[2].get<double>());
  const Eigen::Vector3d axis = R.toRotationMatrix().col(2);
  const auto& m = t["machine"];
  const Eigen::Vector3d o(m["opening_centre"][0].get<double>(), m["opening_centre"][1].get<double>(), m["opening_centre"][2].get<double>());
  const Eigen::Vector3d n(m["front_normal"][0].get<double>(), m["front_normal"][1].get<double>(), m["front_normal"][2].get<double>());
  EXPECT_NEAR((c - o).dot(n), 0.56, 0.035) << "camera distance to the door";
  EXPECT_NEAR(c.z() - o.z(), 0.04, 0.025) << "camera height above the opening centre";
  EXPECT_NEAR(std::asin(-axis.z()) * 180 / M_PI, 15.0, 1.5) << "the door pose looks 15 deg down";
  EXPECT_GT(-axis.dot(n), std::cos(20 * M_PI / 180)) << "the camera faces the front";
}
