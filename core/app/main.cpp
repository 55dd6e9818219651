// The crease command line. Exit codes: 0 ok, 1 ran but found nothing, 2 usage/config error,
// 3 runtime error.
#include "bench.hpp"
#include "suite.hpp"
#include <crease/pipeline.hpp>
#include <crease/reference.hpp>
#include <crease/result.hpp>

#include <algorithm>
#include <cerrno>
#include <malloc.h>
#include <cstring>
#include <filesystem>
#include <unistd.h>
#include <fstream>
#include <iostream>
#include <map>
#include <set>

namespace fs = std::filesystem;
using namespace crease;

namespace {

constexpr int kOk = 0, kNothing = 1, kUsage = 2, kRuntime = 3;

struct UsageError : Error {
  using Error::Error;
};

const char* kMainHelp = R"(crease - clothes perception and manipulation pipelines

usage: crease <command> [options]

commands:
  run PIPELINE      run a pipeline descriptor on its source (or --input) and write results
  validate PIPELINE check a descriptor (plugins, params, wiring) without running it
  plugins           list the plugins found on the search path
  describe NAME     print a plugin's ports and parameters
  docs              write the generated plugin reference (docs/reference/plugins.md)
  bench             time pipelines per stage on recordings (medians, ratios to a baseline)
  sim               generate simulated scenes (Bullet cloth, PicoFlexx model) as datasets
  model             fuse captures of an empty washing machine into the recovery task's model
  judge             judge any grasp on a saved simulated scene; validate the judge
  task              run a task descriptor (bin -> machine loading loop) in simulation, episode by episode
  ros               ROS 1 tools: write PicoFlexx recordings into a bag (when built with ROS 1)

'crease <command> --help' tells more. Plugins are searched in $CREASE_PLUGIN_PATH, then next to
the executable (../lib/crease/plugins), then the install prefix.
exit codes: 0 ok, 1 ran but found nothing, 2 usage or configuration error, 3 runtime error
)";

const std::map<std::string, std::string> kHelp = {
    {"run", R"(usage: crease run PIPELINE [--input FILE|DIR] [--output DIR] [--quiet]

Runs PIPELINE (a YAML descriptor) on its own source, or on --input (a .pcd/.ply file or a
directory of them, read by the 'file' source). With --output, writes DIR/result.json (status,
reason, chosen grasp, candidates, per-stage times in ms) and every stage's debug artefacts (PNG,
PLY); a sequence of several frames gets one sub-directory per frame and DIR/summary.json,
rewritten after every frame. A frame that cannot be read or whose stage fails is recorded there
(status "error" and the reason) and the run goes on with the next. Without --output, prints the
result JSON to standard output.
exit: 0 a grasp was found in some frame, 1 nothing to grasp in any frame (or the pipeline has no
selector), 2 bad descriptor, 3 runtime error (unreadable input, a stage failed; in a sequence:
some frame failed, the others were still run)
)"},
    {"validate", R"(usage: crease validate PIPELINE [--input FILE|DIR]

Loads and checks PIPELINE without running it: plugin names, parameters (types, ranges, unknown
and missing ones), port wiring and types. Every problem is printed as
file:line:column: stage 'id' (plugin): key 'x': what is wrong.
exit: 0 valid, 2 invalid
)"},
    {"plugins", R"(usage: crease plugins

Lists every plugin found on the search path: name, kind, library and one-line description.
)"},
    {"describe", R"(usage: crease describe NAME

Prints plugin NAME's description, typed input and output ports, and parameters with defaults,
units, ranges and docs.
)"},
    {"docs", R"(usage: crease docs [--output DIR]

Writes DIR/plugins.md (default DIR: docs/reference), the plugin reference generated from the
plugins' declarations.
)"},
    {"bench", R"(usage: crease bench PIPELINE [PIPELINE...] [--input FILE|DIR] [--repeat N] [--output DIR]

Runs each pipeline on every frame of --input (without it, of each descriptor's own source) N times (default 5) and prints, per pipeline, the
median wall time of every stage and of the whole frame, and the ratio of each pipeline's total
to the first (the baseline, measured in the same run). With --output, also writes
DIR/bench.json and DIR/bench.png (a bar chart of per-stage medians).

       crease bench --suite NAME [--trials N] [--task T] [--clothes K,K] [--jobs N] [--shard I/N]
                    [--output DIR] [--quiet]
       crease bench merge SHARD_DIR... --output DIR

Runs a benchmark suite (pipelines/bench/suites/NAME.yaml, or a path): every variant descriptor on
the same simulated trials (cloth kinds x seeds per task), each grasp judged. --trials N sets the
trials per cloth kind (default: the suite's); --task T runs one task only, --clothes some of its
cloth kinds (seeds stay those of the full suite). Writes DIR (default bench/NAME): records/ (one JSON
per trial), summary.json and summary.md (success with Wilson 95% intervals per task, variant and
cloth kind; failures by kind), success.png and stages.png. --jobs runs N processes; --shard I/N
runs every N-th scene from the I-th (0-based), for job arrays; `bench merge` combines the shards
and checks that none is missing. Same command, same figures.
)"},
};

struct Args {
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;
  bool help = false;
};

Args parse(int argc, char** argv, int first, const std::vector<std::string>& value_opts,
           const std::vector<std::string>& flag_opts) {
  Args a;
  for (int i = first; i < argc; ++i) {
    std::string s = argv[i];
    if (s == "--help" || s == "-h") {
      a.help = true;
    } else if (s.rfind("--", 0) == 0) {
      std::string name = s.substr(2);
      if (std::find(flag_opts.begin(), flag_opts.end(), name) != flag_opts.end()) {
        a.options[name] = "1";
      } else if (std::find(value_opts.begin(), value_opts.end(), name) != value_opts.end()) {
        if (i + 1 >= argc) throw UsageError("option " + s + " needs a value");
        a.options[name] = argv[++i];
      } else {
        throw UsageError("unknown option " + s);
      }
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

void write_json(const fs::path& p, const nlohmann::json& j) {
  std::ofstream f(p);
  if (!f) throw Error("cannot write " + p.string());
  f << j.dump(2) << "\n";
}

// A frame that could not be read or failed in a stage: recorded, and the run goes on.
nlohmann::json failed_frame_json(const std::string& pipeline, const std::string& frame, const std::string& why) {
  return {{"pipeline", pipeline}, {"frame", frame}, {"status", "error"}, {"reason", why},
          {"grasp", nullptr}, {"candidates", nlohmann::json::array()}};
}

int cmd_run(const Args& a) {
  if (a.positional.size() != 1) throw UsageError("run needs exactly one PIPELINE");
  LoadOptions lo;
  if (a.options.count("input")) lo.input_override = a.options.at("input");
  auto spec = load_pipeline(a.positional[0], Registry::instance(), lo);
  Pipeline pipeline(spec);
  std::string out = a.options.count("output") ? a.options.at("output") : "";
  bool quiet = a.options.count("quiet") != 0;
  std::vector<nlohmann::json> results;
  std::set<std::string> used_names;  // lower-cased: scan.pcd and scan.PCD must not share a folder
  Frame frame;
  int n = 0, ok = 0, grasped = 0, failed = 0;
  std::string last_error;
  auto unique_name = [&](std::string name) {
    auto lower = [](std::string s) {
      for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      return s;
    };
    if (name.empty()) name = "frame";
    std::string u = name;
    for (int k = 2; used_names.count(lower(u)); ++k) u = name + "_" + std::to_string(k);
    used_names.insert(lower(u));
    return u;
  };
  // Written after every frame of a sequence, so a run cut short keeps what it did.
  auto write_summary = [&]() {
    if (out.empty() || results.size() < 2) return;
    nlohmann::json s = {{"pipeline", spec.name}, {"frames", results.size()}, {"ok", ok}, {"grasps", grasped},
                        {"failed", failed}, {"results", results}};
    write_json(fs::path(out) / "summary.json", s);
  };
  auto report = [&](const nlohmann::json& j, double ms) {
    if (quiet) return;
    std::cerr << "[" << n << "] " << j["frame"].get<std::string>() << ": " << j["status"].get<std::string>()
              << (j["reason"].get<std::string>().empty() ? "" : " (" + j["reason"].get<std::string>() + ")");
    if (ms >= 0) std::cerr << ", " << ms << " ms";
    std::cerr << "\n";
  };
  // Frames are written to a per-frame folder first; a single-frame run is then moved up so
  // that DIR/result.json sits at the top, as users expect.
  while (true) {
    bool got = false;
    try {
      got = pipeline.next(frame);
    } catch (const InputError& e) {
      const std::string name = pipeline.source_frame_name();
      if (name.empty() || e.what() == last_error) throw;  // a source that cannot move on
      last_error = e.what();
      ++n;
      ++failed;
      const std::string dir_name = unique_name(name);
      auto j = failed_frame_json(spec.name, dir_name, e.what());
      if (!out.empty()) {
        fs::create_directories(fs::path(out) / dir_name);
        write_json(fs::path(out) / dir_name / "result.json", j);
      }
      results.push_back(j);
      report(j, -1);
      write_summary();
      continue;
    }
    if (!got) break;
    frame.name = unique_name(frame.name);
    std::string dir;
    if (!out.empty()) {
      dir = (fs::path(out) / frame.name).string();
      fs::create_directories(dir);
    }
    ++n;
    nlohmann::json j;
    try {
      pipeline.process(frame, dir);
      j = frame_result_json(frame, spec);
      ok += frame.status == "ok";
      grasped += !j["grasp"].is_null();
    } catch (const Error& e) {  // a stage failed on this frame: keep its pictures, go on
      ++failed;
      j = failed_frame_json(spec.name, frame.name, e.what());
    }
    if (!dir.empty()) write_json(fs::path(dir) / "result.json", j);
    report(j, j.contains("timings_ms") ? j["timings_ms"]["total"].get<double>() : -1.0);
    results.push_back(j);
    write_summary();
  }
  if (n == 0) throw InputError("the source produced no frame");
  if (!out.empty() && n == 1) {  // flatten: DIR/result.json and artefacts directly in DIR
    fs::path sub = fs::path(out) / results[0]["frame"].get<std::string>();
    for (const auto& e : fs::directory_iterator(sub)) fs::rename(e.path(), fs::path(out) / e.path().filename());
    fs::remove(sub);
  } else if (out.empty()) {
    std::cout << (n == 1 ? results[0].dump(2) : nlohmann::json(results).dump(2)) << "\n";
  }
  if (failed > 0) {
    if (n == 1) throw Error(results[0]["reason"].get<std::string>());
    std::cerr << "crease run: " << failed << " of " << n << " frames failed" << (out.empty() ? "" : " (see " + (fs::path(out) / "summary.json").string() + ")") << "\n";
    return kRuntime;
  }
  if (spec.grasp_key.empty() && !quiet)
    std::cerr << "crease run: " << spec.name << " has no stage that outputs a grasp: exit 1 (nothing to grasp)\n";
  return grasped > 0 ? kOk : kNothing;
}

int cmd_validate(const Args& a) {
  if (a.positional.size() != 1) throw UsageError("validate needs exactly one PIPELINE");
  LoadOptions lo;
  if (a.options.count("input")) lo.input_override = a.options.at("input");
  auto spec = load_pipeline(a.positional[0], Registry::instance(), lo);
  Pipeline p(spec);  // configure() checks that need more than one parameter
  std::cout << a.positional[0] << ": ok (" << spec.name << ": source '" << spec.source.plugin << "', "
            << spec.stages.size() << " stages)\n";
  return kOk;
}

int cmd_plugins(const Args&) {
  auto& r = Registry::instance();
  int problems = 0;
  if (r.names().empty()) {
    std::cout << "no plugins found; searched:";
    for (const auto& p : r.search_path()) std::cout << " " << p;
    std::cout << "\n";
  }
  for (const auto& n : r.names()) {
    try {
      const auto& p = r.load(n);
      std::printf("%-24s %-10s %s\n", n.c_str(), plugin_kind_name(p.info.kind), p.info.description.c_str());
    } catch (const Error& e) {  // one broken plugin does not hide the others
      ++problems;
      std::printf("%-24s %-10s cannot be loaded: %s\n", n.c_str(), "?", e.what());
    }
  }
  std::fflush(stdout);
  for (const auto& p : r.problems()) std::cerr << "crease plugins: " << p << "\n";
  // Duplicates are already counted as unloadable above.
  for (const auto& p : r.problems()) problems += p.rfind("skipped", 0) == 0;
  if (problems > 0) {
    std::cerr << "crease plugins: " << problems << " problem" << (problems == 1 ? "" : "s") << " found\n";
    return kRuntime;
  }
  return kOk;
}

int cmd_describe(const Args& a) {
  if (a.positional.size() != 1) throw UsageError("describe needs exactly one plugin NAME");
  const auto& p = Registry::instance().load(a.positional[0]);
  std::cout << describe_plugin(p.info) << "  library: " << p.manifest.library_path << "\n";
  if (p.info.kind == PluginKind::robot) {
    // What the robot gives the stages, with its default parameters: arm, gripper, camera mount.
    ParamValues defaults;
    for (const auto& s : p.info.params)
      if (s.default_value) defaults.set(s.name, *s.default_value);
    auto robot = p.create_robot();
    robot->configure(defaults);
    const auto& arm = robot->arm();
    std::printf("  with its defaults:\n    arm: %s %s, %d joints (elbow: %s)\n", arm.robot.c_str(), arm.arm.c_str(), arm.dof(),
                arm.joints[static_cast<std::size_t>(std::clamp(arm.elbow_joint, 0, arm.dof() - 1))].name.c_str());
    const auto q = robot->observation_joints();
    for (int i = 0; i < arm.dof(); ++i) {
      const auto& J = arm.joints[static_cast<std::size_t>(i)];
      std::printf("      %-12s [%7.3f, %7.3f] rad, %.2f rad/s; observation %7.3f\n", J.name.c_str(), J.lower, J.upper, J.max_velocity, q[i]);
    }
    const auto& g = robot->gripper();
    std::printf("    gripper: fingers %.4f m long, pads %.3f m wide, %.3f m thick; gap %.3f open, %.3f closed\n", g.finger_length_m,
                g.pad_width_m, g.finger_thickness_m, g.open_gap_m, g.closed_gap_m);
    const Eigen::Isometry3d X = robot->camera_in_base();
    const Eigen::Vector3d z = X.linear().col(2);
    std::printf("    camera at the observation pose: (%.3f, %.3f, %.3f) m in the base frame, looking along (%.2f, %.2f, %.2f)\n",
                X.translation().x(), X.translation().y(), X.translation().z(), z.x(), z.y(), z.z());
    std::printf("    bin lift: %.2f m\n", robot->lift_height_m());
  }
  return kOk;
}

int cmd_docs(const Args& a) {
  std::string out = a.options.count("output") ? a.options.at("output") : "docs/reference";
  auto& r = Registry::instance();
  std::vector<PluginInfo> infos;
  for (const auto& n : r.names()) infos.push_back(r.load(n).info);
  fs::create_directories(out);
  std::ofstream f(fs::path(out) / "plugins.md");
  if (!f) throw Error("cannot write " + (fs::path(out) / "plugins.md").string());
  f << reference_markdown(infos);
  std::cout << "wrote " << (fs::path(out) / "plugins.md").string() << " (" << infos.size() << " plugins)\n";
  return kOk;
}

int whole_number(const Args& a, const std::string& opt, int min) {
  const std::string& v = a.options.at(opt);
  std::size_t used = 0;
  int x = 0;
  try {
    x = std::stoi(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (v.empty() || used != v.size() || x < min)
    throw UsageError("--" + opt + " needs a whole number >= " + std::to_string(min) + ", got '" + v + "'");
  return x;
}

int cmd_bench(const Args& a) {
  if (!a.positional.empty() && a.positional[0] == "merge") {
    if (!a.options.count("output")) throw UsageError("bench merge needs --output DIR");
    if (a.positional.size() < 2) throw UsageError("bench merge needs the shard folders: crease bench merge SHARD_DIR... --output DIR");
    merge_suite({a.positional.begin() + 1, a.positional.end()}, a.options.at("output"), std::cout);
    return kOk;
  }
  if (a.options.count("suite")) {
    if (!a.positional.empty() || a.options.count("input") || a.options.count("repeat"))
      throw UsageError("bench --suite takes no PIPELINE, --input or --repeat: the suite names its descriptors and trials");
    SuiteOptions o;
    o.suite = a.options.at("suite");
    if (a.options.count("trials")) o.trials = whole_number(a, "trials", 1);
    if (a.options.count("task")) o.task = a.options.at("task");
    if (a.options.count("clothes")) {
      std::stringstream list(a.options.at("clothes"));
      for (std::string c; std::getline(list, c, ',');)
        if (!c.empty()) o.clothes.push_back(c);
      if (o.clothes.empty()) throw UsageError("--clothes needs cloth kinds, comma-separated");
    }
    if (a.options.count("jobs")) o.jobs = whole_number(a, "jobs", 1);
    if (a.options.count("shard")) {
      try {
        parse_shard(a.options.at("shard"), o.shard_index, o.shard_count);
      } catch (const Error& e) {
        throw UsageError(e.what());
      }
    }
    if (a.options.count("output")) o.output_dir = a.options.at("output");
    o.progress = !a.options.count("quiet");
    run_suite(o, std::cout);
    return kOk;
  }
  if (a.options.count("trials") || a.options.count("jobs") || a.options.count("shard") || a.options.count("task") ||
      a.options.count("clothes"))
    throw UsageError("--trials, --task, --clothes, --jobs and --shard go with --suite");
  if (a.positional.empty()) throw UsageError("bench needs at least one PIPELINE (or --suite NAME)");
  BenchOptions o;
  o.pipelines = a.positional;
  if (a.options.count("input")) o.input = a.options.at("input");
  if (a.options.count("repeat")) o.repeat = whole_number(a, "repeat", 1);
  if (a.options.count("output")) o.output_dir = a.options.at("output");
  if (o.repeat < 1) throw UsageError("--repeat must be >= 1");
  run_bench(o, std::cout);
  return kOk;
}

}  // namespace

int main(int argc, char** argv) {
  // A 640x480 frame allocates and frees tens of MB per stage (clouds, fields, moment images).
  // glibc hands blocks over 128 kB back to the kernel at free() and page-faults them in again
  // on the next frame, which cost more than the computation in a VM here. Keep blocks up to
  // 32 MB (glibc's ceiling) in the heap and never trim it.
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h" ||
      std::string(argv[1]) == "help") {
    std::cout << kMainHelp;
    return argc < 2 ? kUsage : kOk;
  }
  std::string cmd = argv[1];
  if (cmd == "sim" || cmd == "model" || cmd == "judge" || cmd == "task" || cmd == "ros") {
    // git-style: `crease sim ...` runs the `crease-sim` next to this executable (and `crease
    // model` runs `crease-model`), so the core CLI links neither the physics engine nor PCL.
    const auto exe = std::filesystem::read_symlink("/proc/self/exe").parent_path() / ("crease-" + cmd);
    if (cmd == "ros" && !std::filesystem::exists(exe)) {
      std::cerr << "crease ros: not built: the ROS 1 packages were missing when crease was configured "
                   "(bash scripts/install-deps.sh installs them; then rebuild)\n";
      return kRuntime;
    }
    std::vector<char*> args;
    std::string path = exe.string();
    args.push_back(path.data());
    for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
    args.push_back(nullptr);
    execv(path.c_str(), args.data());
    std::cerr << "crease " << cmd << ": cannot run " << path << ": " << std::strerror(errno) << "\n";
    return kRuntime;
  }
  try {
    static const std::map<std::string, std::pair<std::vector<std::string>, std::vector<std::string>>> opts = {
        {"run", {{"input", "output"}, {"quiet"}}}, {"validate", {{"input"}, {}}}, {"plugins", {{}, {}}},
        {"describe", {{}, {}}}, {"docs", {{"output"}, {}}}, {"bench", {{"input", "repeat", "output", "suite", "trials", "jobs", "shard", "task", "clothes"}, {"quiet"}}}};
    auto it = opts.find(cmd);
    if (it == opts.end()) throw UsageError("unknown command '" + cmd + "' (see crease --help)");
    Args a = parse(argc, argv, 2, it->second.first, it->second.second);
    if (a.help) {
      std::cout << kHelp.at(cmd);
      return kOk;
    }
    if (cmd == "run") return cmd_run(a);
    if (cmd == "validate") return cmd_validate(a);
    if (cmd == "plugins") return cmd_plugins(a);
    if (cmd == "describe") return cmd_describe(a);
    if (cmd == "docs") return cmd_docs(a);
    if (cmd == "bench") return cmd_bench(a);
  } catch (const UsageError& e) {
    std::cerr << "crease " << cmd << ": " << e.what() << "\n";
    return kUsage;
  } catch (const ConfigError& e) {
    std::cerr << "crease " << cmd << ": " << e.what() << "\n";
    return kUsage;
  } catch (const UnknownPluginError& e) {
    std::cerr << "crease " << cmd << ": " << e.what() << "\n";
    return kUsage;
  } catch (const std::exception& e) {
    std::cerr << "crease " << cmd << ": error: " << e.what() << "\n";
    return kRuntime;
  }
  return kUsage;
}
