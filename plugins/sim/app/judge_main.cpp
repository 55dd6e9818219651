// crease judge: judge any grasp on a saved simulated scene, or validate the judge itself on
// scripted grasps whose outcome a roboticist can predict (docs/simulation.md, "Judge validation").
#include <crease/error.hpp>
#include <crease/processes.hpp>
#include <crease/geometry.hpp>
#include <crease/sim/judge.hpp>
#include <crease/sim/scene.hpp>
#include <crease/sim/scripted.hpp>
#include <crease/stats.hpp>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace {

using nlohmann::json;
namespace fs = std::filesystem;
using namespace crease;
using namespace crease::sim;

constexpr int kOk = 0, kUsage = 2, kRuntime = 3;

const char* kUsageText =
    "usage: crease judge --scene DIR --grasp GRASP.json [--pinch-model M] [--frame camera|world]\n"
    "       crease judge --validate [--scenes N] [--seed S] [--cloth K] [--per-class K]\n"
    "                    [--pinch-model force_limited|kinematic|both] [--bite MIN,FULL] [--press N]\n"
    "                    [--depth M] [--open-gap M] [--jobs N]\n"
    "                    [--output DIR]\n"
    "Judging: DIR is a `crease sim` scene folder (truth.json + cloth_<i>.ply). GRASP.json holds a\n"
    "grasp as in result.json's `grasp` (position, orientation_xyzw; camera optical frame unless\n"
    "--frame world), or a whole result.json. Prints the outcome as JSON: success (0/1) and reason\n"
    "first. Exit 0 when judged (whatever the outcome), 2 on a usage error, 3 on bad input.\n"
    "Validation: N bin scenes (default 10) from seed S (default 500) with cloth K (default towel);\n"
    "per scene up to K grasps of each scripted class (default 1): ridge across, ridge along, flat\n"
    "single layer, single-layer edge, a one- or two-node pinch, empty. Prints a Markdown table with\n"
    "Wilson 95% intervals; --output DIR writes validation.json (every trial) and validation.md.\n"
    "--bite MIN,FULL overrides the force-limited pinch's calibration (the bite, in face-on 1 cm\n"
    "cells, where the pads start to clamp and where they take the whole squeeze; default the\n"
    "grasp_judge plugin's) to see how the verdicts move with it. --press N: the force-limited\n"
    "descent stops at N newtons on the jaw tips (default 2; a planner's press_force). --depth M:\n"
    "the tips aim M metres past the target (default 0.015; a planner's depth_below_target).\n"
    "--open-gap M: the jaws descend open M metres (default the gripper's open_gap, 0.07; a\n"
    "planner's approach_gap).\n";

struct UsageError : Error {
  using Error::Error;
};

// What the command line overrides in the judge's defaults: the pinch calibration, the press.
struct Overrides {
  std::pair<double, double> bite{0, 0};  // {0, 0}: the default
  double press_N = 0;                    // 0: the default descent force limit
  double depth_m = -1;                   // < 0: the default depth past the target
  double open_gap_m = 0;                 // 0: the gripper's open gap
  void apply(JudgeParams& p) const {
    if (open_gap_m > 0) p.gripper.open_gap_m = open_gap_m;
    if (bite.second > 0) std::tie(p.bite_min, p.bite_full) = bite;
    if (press_N > 0) p.descent_force_limit_N = press_N;
    if (depth_m >= 0) p.depth_below_target_m = depth_m;
  }
};

Eigen::Vector3d vec3(const json& j, const std::string& what) {
  if (!j.is_array() || j.size() != 3) throw InputError(what + " must be an array of 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[static_cast<std::size_t>(i)].is_number()) throw InputError(what + " must be an array of 3 numbers");
    v[i] = j[static_cast<std::size_t>(i)].get<double>();
  }
  if (!v.allFinite()) throw InputError(what + " is not finite");
  return v;
}

GraspPose grasp_from_json(const json& j0, const std::string& file) {
  const json& j = j0.contains("grasp") ? j0.at("grasp") : j0;
  if (j.is_null()) throw InputError(file + ": the result has no grasp (grasp: null)");
  if (!j.is_object() || !j.contains("position")) throw InputError(file + ": no grasp object with a `position`");
  GraspPose g;
  g.position = vec3(j.at("position"), file + ": position");
  if (j.contains("orientation_xyzw")) {
    const auto& q = j.at("orientation_xyzw");
    if (!q.is_array() || q.size() != 4) throw InputError(file + ": orientation_xyzw must be 4 numbers");
    Eigen::Quaterniond Q(q[3].get<double>(), q[0].get<double>(), q[1].get<double>(), q[2].get<double>());
    if (!(Q.norm() > 0.5 && Q.norm() < 1.5)) throw InputError(file + ": orientation_xyzw is not a unit quaternion");
    g.rotation = Q.normalized().toRotationMatrix();
  } else if (j.contains("approach_axis") && j.contains("sliding_axis")) {
    g = GraspPose::from_axes(g.position, vec3(j.at("approach_axis"), file + ": approach_axis"), vec3(j.at("sliding_axis"), file + ": sliding_axis"));
  } else {
    throw InputError(file + ": the grasp needs orientation_xyzw, or approach_axis and sliding_axis");
  }
  return g;
}

json outcome_json(const JudgeOutcome& o, const JudgeParams& p) {
  json j;
  j["success"] = o.success ? 1 : 0;
  j["reason"] = o.reason;
  j["task"] = o.task;
  j["pinch_model"] = pinch_model_name(p.pinch_model);
  j["open_gap_m"] = p.gripper.open_gap_m;
  if (o.task == "recovery") {
    j["full_success"] = o.full_success ? 1 : 0;
    j["inside_before"] = o.inside_before;
    j["inside_after"] = o.inside_after;
    j["outside_after"] = o.outside_after;
  } else {
    j["fraction_above_rim"] = o.fraction_above_rim;
  }
  j["anchored_nodes"] = o.anchored_nodes;
  j["pinched_layers"] = o.pinched_layers;
  j["pinch_face_on"] = o.pinch_face_on;
  j["pinch_from_edge_m"] = std::isfinite(o.pinch_from_edge_m) ? json(o.pinch_from_edge_m) : json(nullptr);
  j["hold_capacity_N"] = std::isfinite(o.hold_capacity_N) ? json(o.hold_capacity_N) : json(nullptr);
  j["peak_load_N"] = o.peak_load_N;
  j["slipped"] = o.slipped ? 1 : 0;
  j["descent_force_N"] = o.descent_force_N;
  j["descent_force_stop"] = o.descent_force_stop ? 1 : 0;
  j["tip_height_m"] = o.tip_height_m;
  j["collision_before_close"] = o.collision_before_close ? 1 : 0;
  if (!o.collision_with.empty()) j["collision_with"] = o.collision_with;
  j["target_to_cloth_m"] = o.target_to_cloth_m;
  j["simulated_s"] = o.simulated_s;
  j["wall_s"] = o.wall_s;
  return j;
}

std::vector<PinchModel> models_from(const std::string& name) {
  if (name == "both") return {PinchModel::kinematic, PinchModel::force_limited};
  return {pinch_model_from_name(name)};
}

int judge_one(const std::string& scene_dir, const std::string& grasp_file, const std::string& model, const std::string& frame, const Overrides& bite) {
  if (frame != "camera" && frame != "world") throw UsageError("--frame must be camera or world");
  const Truth truth = load_truth(scene_dir);
  std::ifstream in(grasp_file);
  if (!in) throw InputError("cannot read " + grasp_file + ": " + std::strerror(errno));
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    throw InputError(grasp_file + ": not JSON: " + e.what());
  }
  GraspPose g = grasp_from_json(j, grasp_file);
  if (frame == "camera") {
    g.position = truth.X_WC * g.position;
    g.rotation = truth.X_WC.rotation() * g.rotation;
  }
  JudgeParams p;
  p.pinch_model = pinch_model_from_name(model);
  bite.apply(p);
  const auto o = judge_grasp(truth, g, p);
  json out = outcome_json(o, p);
  out["scene"] = truth.spec.id();
  std::cout << out.dump(2) << "\n";
  return kOk;
}

// One scene's validation trials, as JSON records.
std::vector<json> validate_scene(const SceneSpec& spec, int per_class, const std::vector<PinchModel>& models, const Overrides& bite) {
  const auto truth = cached_scene(spec);
  std::vector<json> records;
  for (const auto k : scripted_classes())
    for (int which = 0; which < per_class; ++which) {
      const auto g = scripted_grasp(*truth, k, which);
      if (!g) break;
      for (const auto model : models) {
        JudgeParams p;
        p.pinch_model = model;
        p.max_pinched_nodes = g->max_pinched_nodes;
        bite.apply(p);
        const auto o = judge_grasp(*truth, g->pose_W, p);
        json r = outcome_json(o, p);
        r["scene"] = spec.id();
        r["class"] = scripted_class_name(k);
        r["which"] = which;
        r["where"] = g->where;
        r["max_pinched_nodes"] = g->max_pinched_nodes;
        records.push_back(std::move(r));
      }
    }
  return records;
}

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char text[128];
  std::snprintf(text, sizeof text, f, a, b, c);
  return text;
}

int validate(int scenes, std::uint64_t seed, const std::string& cloth, int per_class, const std::string& model, const Overrides& bite,
             int jobs, const std::string& output) {
  if (scenes < 1 || per_class < 1 || jobs < 1) throw UsageError("--scenes, --per-class and --jobs must be at least 1");
  const auto models = models_from(model);
  cloth_kind(cloth);
  auto spec_of = [&](int i) {
    SceneSpec s;
    s.kind = SceneKind::bin;
    s.cloths = {cloth};
    s.seed = seed + static_cast<std::uint64_t>(i);
    return s;
  };
  // Scenes are independent: shared out to `jobs` processes (Bullet keeps process-wide state, so
  // processes, not threads); each child writes its records to a file, read back in scene order.
  const fs::path tmp = fs::temp_directory_path() / ("crease-judge-" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const auto t0 = std::chrono::steady_clock::now();
  auto work = [&](int jid) {
    for (int i = jid; i < scenes; i += jobs) {
      const auto recs = validate_scene(spec_of(i), per_class, models, bite);
      std::ofstream f(tmp / ("scene_" + std::to_string(i) + ".json"));
      f << json(recs).dump();
      f.close();
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      int done = 0;  // scenes finished by every job: the files written so far
      for (const auto& e : fs::directory_iterator(tmp)) done += e.path().extension() == ".json";
      std::fprintf(stderr, "\r[judge validation] scene %d/%d  %.0f s elapsed, ~%.0f s left   ", done, scenes, el, el / done * (scenes - done));
    }
  };
  const int failed = run_in_processes(jobs, work, "crease judge --validate");
  std::fprintf(stderr, "\n");
  std::vector<json> records;
  for (int i = 0; i < scenes; ++i) {
    std::ifstream f(tmp / ("scene_" + std::to_string(i) + ".json"));
    if (!f) continue;
    json recs;
    f >> recs;
    for (auto& r : recs) records.push_back(r);
  }
  fs::remove_all(tmp);
  if (failed) throw Error(std::to_string(failed) + " validation job(s) failed (see above)");

  // Table: class x model.
  std::ostringstream md;
  md << "Judge validation: " << scenes << " bin scenes (" << cloth << ", seeds " << seed << "-" << seed + static_cast<std::uint64_t>(scenes) - 1
     << "), up to " << per_class << " grasp(s) per class and scene, descent stopped at "
     << fmt("%.1f", [&] { JudgeParams p; bite.apply(p); return p.descent_force_limit_N; }()) << " N.\n\n";
  md << "| class | pinch model | success | Wilson 95% | mean nodes pinched | slipped | empty |\n|---|---|---|---|---|---|---|\n";
  for (const auto k : scripted_classes())
    for (const auto m : models) {
      int n = 0, ok = 0, slipped = 0, empty = 0;
      double nodes = 0;
      for (const auto& r : records)
        if (r["class"] == scripted_class_name(k) && r["pinch_model"] == pinch_model_name(m)) {
          ++n;
          ok += r["success"].get<int>();
          slipped += r["slipped"].get<int>();
          empty += r["anchored_nodes"].get<int>() == 0;
          nodes += r["anchored_nodes"].get<int>();
        }
      const auto [lo, hi] = wilson_interval(ok, n);
      md << "| " << scripted_class_name(k) << " | " << pinch_model_name(m) << " | " << ok << "/" << n << " | "
         << (n ? fmt("%.2f-%.2f", lo, hi) : "-") << " | " << (n ? fmt("%.1f", nodes / n) : "-") << " | " << slipped << " | " << empty << " |\n";
    }
  std::cout << md.str();
  std::printf("%zu trials in %.0f s\n", records.size(), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  if (!output.empty()) {
    fs::create_directories(output);
    std::ofstream(fs::path(output) / "validation.json") << json(records).dump(1) << "\n";
    std::ofstream(fs::path(output) / "validation.md") << md.str();
  }
  return kOk;
}

int run(int argc, char** argv) {
  std::string scene, grasp, model = "force_limited", frame = "camera", cloth = "towel", output;
  bool do_validate = false;
  int scenes = 10, per_class = 1, jobs = 1;
  Overrides overrides;
  auto& bite = overrides.bite;
  std::uint64_t seed = 500;
  auto integer = [](const std::string& opt, const std::string& v) {
    std::size_t used = 0;
    long long x = 0;
    try {
      x = std::stoll(v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != v.size() || v.empty() || x < 0) throw UsageError(opt + " needs a non-negative whole number, got '" + v + "'");
    return x;
  };
  // A number in (lo, hi] (or [lo, hi] with lo_inclusive).
  auto real = [](const std::string& opt, const std::string& v, double lo, bool lo_inclusive, double hi, const std::string& what) {
    std::size_t used = 0;
    double x = std::numeric_limits<double>::quiet_NaN();
    try {
      x = std::stod(v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != v.size() || !std::isfinite(x) || x > hi || x < lo || (!lo_inclusive && x == lo))
      throw UsageError(opt + " needs " + what + ", got '" + v + "'");
    return x;
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw UsageError("option " + a + " needs a value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") { std::cout << kUsageText; return kOk; }
    else if (a == "--scene") scene = value();
    else if (a == "--grasp") grasp = value();
    else if (a == "--pinch-model") model = value();
    else if (a == "--frame") frame = value();
    else if (a == "--validate") do_validate = true;
    else if (a == "--scenes") scenes = static_cast<int>(integer(a, value()));
    else if (a == "--seed") seed = static_cast<std::uint64_t>(integer(a, value()));
    else if (a == "--cloth") cloth = value();
    else if (a == "--per-class") per_class = static_cast<int>(integer(a, value()));
    else if (a == "--jobs") jobs = static_cast<int>(integer(a, value()));
    else if (a == "--output") output = value();
    else if (a == "--bite") {
      const std::string v = value();
      std::size_t used = 0, used2 = 0;
      const auto comma = v.find(',');
      try {
        if (comma != std::string::npos) {
          bite.first = std::stod(v.substr(0, comma), &used);
          bite.second = std::stod(v.substr(comma + 1), &used2);
        }
      } catch (const std::exception&) {
        used = 0;
      }
      if (comma == std::string::npos || used != comma || used2 != v.size() - comma - 1 || !(bite.first >= 0) || !(bite.second > bite.first) ||
          !std::isfinite(bite.second))
        throw UsageError("--bite needs MIN,FULL with 0 <= MIN < FULL (face-on cells), got '" + v + "'");
    }
    else if (a == "--press") overrides.press_N = real(a, value(), 0, false, 1e6, "a force in N above 0");
    else if (a == "--open-gap") overrides.open_gap_m = real(a, value(), 0.02, true, 0.2, "a gap in m from 0.02 to 0.2");
    else if (a == "--depth") overrides.depth_m = real(a, value(), 0, true, 0.2, "a distance in m from 0 to 0.2");
    else throw UsageError("unknown option '" + a + "'");
  }
  if (do_validate) return validate(scenes, seed, cloth, per_class, model, overrides, jobs, output);
  if (scene.empty() || grasp.empty()) throw UsageError("give --scene DIR and --grasp GRASP.json, or --validate");
  return judge_one(scene, grasp, model, frame, overrides);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "crease judge: " << e.what() << "\n" << kUsageText;
    return kUsage;
  } catch (const std::exception& e) {
    std::cerr << "crease judge: error: " << e.what() << "\n";
    return kRuntime;
  }
}
