// `crease task`: runs a task descriptor, a small behaviour tree that sequences perception
// pipelines and the robot's motions in the simulated world, over one or more episodes. The bin
// and the machine are two worlds side by side; each step renders the current scene, runs the
// pipeline on it, executes the planned grasp in the world (the judge's physics) and hands the
// world it leaves behind to the next step. docs/09-load-a-machine.md describes the descriptor.
#include <cloud_io.hpp>
#include <crease/control/task_priority.hpp>
#include <crease/control/waypoints.hpp>
#include <crease/error.hpp>
#include <crease/geometry.hpp>
#include <crease/perception/debug_image.hpp>
#include <crease/picoflexx/simulated.hpp>
#include <crease/pipeline.hpp>
#include <crease/processes.hpp>
#include <crease/result.hpp>
#include <crease/sim/episode.hpp>
#include <crease/stats.hpp>
#include <crease/yaml.hpp>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <regex>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {
constexpr int kOk = 0, kUsage = 2, kRuntime = 3;
struct UsageError : crease::Error {
  using Error::Error;
};

const char* kHelp =
    "usage: crease task TASK.yaml [options]\n"
    "       crease task merge SHARD_DIR... --output DIR\n"
    "       crease task compare BASE_DIR VARIANT_DIR... [--output DIR]\n"
    "Runs a task descriptor (a behaviour tree of pick / load / recover over the bin and machine\n"
    "pipelines) in the simulated world, episode after episode.\n"
    "  --seed N           first episode seed (default: the descriptor's)\n"
    "  --episodes N       episodes, seeds N, N+1, ... (default 1)\n"
    "  --clothes A,B,..   the bin's clothes (default: the descriptor's)\n"
    "  --pipeline K=FILE  use FILE for the descriptor's pipeline K (a variant: pick=..., recover=...;\n"
    "                     K must be one the task declares)\n"
    "  --output DIR       where to write (default out/<task name>)\n"
    "  --jobs N           run episodes in N processes at once (default 1); the figures do not change\n"
    "  --shard I/N        run only episodes I, I+N, I+2N, ... (0 <= I < N) of the seed range, as\n"
    "                     `crease bench` does; `crease task merge SHARD_DIR... --output DIR` combines them\n"
    "  --quiet            no progress lines\n"
    "  --check            check the descriptor and every pipeline it names, run no episode\n"
    "Writes DIR/episode_<seed>/ (one folder per step with the scene, the pipeline's result.json\n"
    "and pictures; episode.json; episode.png, the run as a strip of frames) and DIR/summary.json,\n"
    "DIR/summary.md. Exit 0 when every episode ran (whatever its outcome), 2 usage, 3 errors.\n"
    "compare: runs of the same task on the same seeds (each a --output or merge DIR with its\n"
    "summary.json), paired seed by seed against the first: per-seed grasps, slips, door misses and\n"
    "completion, the means, fewer / same / more grasps than the base and the two-sided sign test on\n"
    "them. Prints Markdown; --output DIR also writes compare.md, compare.json and compare.png.\n";

// ------------------------------------------------------------------ the task descriptor
struct Node {
  enum Kind { act, sequence, repeat, branch } kind = act;
  std::string action;  // pick, load, recover
  std::string pipeline;  // pick, recover: the descriptor's pipeline it runs (default: the action's name)
  double depth_m = 0.2;  // load: how far past the front the hand carries the cloth
  double feed_m = 0.0;   // load: how far the hand then rises inside the drum before it lets go
  // load: "planned", the robot's arm carries the cloth (tracked by the task-priority controller,
  // as deep as it reaches); "scripted", the cloth's hold is moved along the path, reach unchecked.
  std::string motion = "planned";
  // recover: a fallback target this near (world, m) to a fallback door grasp of the episode that
  // closed on nothing is not grasped again; the step gives up (0: it is). Also the radius of a
  // spot for `tries_per_spot`.
  double give_up_within_m = 0.03;
  // recover: a target within `give_up_within` of this many door grasps of the episode is not
  // grasped again, whatever they did; the step gives up (0: no limit).
  int tries_per_spot = 3;
  // pick: a spot where two picks of the episode slipped within this distance (world, m) of each
  // other is passed to the pipeline's selector to avoid (its `avoid_points`); 0: not.
  double avoid_slip_spots_m = 0.0;
  int line = 0, column = 0;  // where the action's avoid_slip_spots is written (1-based)
  std::vector<Node> children;  // sequence; repeat: [do]; branch: [then, else?]
  std::vector<std::string> condition;  // repeat: until; branch: if (any of them: "A or B")
  int max = 1;
};

struct Task {
  std::string name, description, file;
  std::vector<std::string> clothes;  // the bin's
  std::string stiffness = "default";
  bool machine = false;              // an empty machine beside the bin
  std::string hanging;               // a machine with this cloth left hanging (suite c)
  std::string machine_scene;         // or a saved door scene (its folder), the camera where it was
  std::string bin_scene;             // a saved bin scene (its folder) instead of a generated bin
  // Where the machine stands for the robot at its door observation pose: the opening centre this
  // far ahead of the camera (horizontally, on its heading) and this far below it; installed
  // within this much (m per axis, deg of yaw).
  double door_distance_m = 0.56, door_below_camera_m = 0.04;
  std::vector<double> placement_error = {0.02, 3.0};
  std::uint64_t seed = 1;
  std::map<std::string, std::string> pipelines;  // by name: pick, recover, and any the tree names
  std::map<std::string, YAML::Mark> pipeline_marks;  // where each is declared (unused ones are reported there)
  Node tree;
};

// slipped: the last pick grasped cloth that slipped out of the jaws (a real gripper sees it: the
// fingers close on nothing as the arm lifts), so the tree can try again differently.
// door_slipped: the last recover step's pinch slipped before the push (as `slipped`, at the door).
// gave_up: the last recover step did not grasp: its target is where a door grasp closed on nothing
// before (cloth lying flat on the front; the gripper's fingers report closing fully), or where
// `tries_per_spot` door grasps went before.
const std::set<std::string> kConditions = {"bin_empty", "nothing_hangs", "holding", "slipped", "door_slipped", "gave_up"};
const char* const kConditionList = "bin_empty, nothing_hangs, holding, slipped, door_slipped, gave_up";

// A condition: one name, or several joined by " or " (true when any is).
std::vector<std::string> parse_condition(crease::yaml::Checker& c, const YAML::Node& parent, const char* key) {
  std::vector<std::string> any;
  const std::string text = c.text(parent, key).value_or("");
  if (text.empty()) return any;
  std::size_t from = 0;
  while (true) {
    const std::size_t at = text.find(" or ", from);
    std::string name = text.substr(from, at == std::string::npos ? std::string::npos : at - from);
    name.erase(0, name.find_first_not_of(' '));
    name.erase(name.find_last_not_of(' ') + 1);
    if (!kConditions.count(name))
      c.add(parent[key], key, "unknown condition '" + name + "'; known: " + kConditionList + " (or several joined by ' or ')");
    any.push_back(name);
    if (at == std::string::npos) break;
    from = at + 4;
  }
  return any;
}

// The pipeline an action runs: `pipelines.<name>`, which must exist.
// A stage the task can pass spots to avoid: a selector that declares `avoid_points`.
bool takes_avoid_points(const crease::StageSpec& st) {
  if (st.loaded->info.kind != crease::PluginKind::selector) return false;
  for (const auto& p : st.loaded->info.params)
    if (p.name == "avoid_points") return true;
  return false;
}

// Every pick node with avoid_slip_spots names a pipeline one of whose selectors takes the spots;
// said before the first episode, not after the second slip.
void check_avoid_points(const Node& n, const Task& t) {
  for (const auto& ch : n.children) check_avoid_points(ch, t);
  if (n.kind != Node::act || n.action != "pick" || n.avoid_slip_spots_m <= 0) return;
  const auto spec = crease::load_pipeline(t.pipelines.at(n.pipeline), crease::Registry::instance(), {std::string("/dev/null")});
  std::string selectors;
  for (const auto& st : spec.stages) {
    if (takes_avoid_points(st)) return;
    if (st.loaded->info.kind == crease::PluginKind::selector) selectors += (selectors.empty() ? "" : ", ") + st.id + " (" + st.plugin + ")";
  }
  crease::Diagnostic d;
  d.file = t.file, d.line = n.line, d.column = n.column, d.key = "avoid_slip_spots";
  d.message = "the pick runs pipelines." + n.pipeline + " (" + t.pipelines.at(n.pipeline) + "), and none of its selectors takes avoid_points (its selectors: " +
              (selectors.empty() ? "none" : selectors) +
              "; highest_above_floor does): run one that does, or set the pick's avoid_slip_spots to 0";
  throw crease::ConfigError({d});
}

void check_pipeline(crease::yaml::Checker& c, const YAML::Node& at, const std::string& action, const std::string& name, const Task& t) {
  if (!t.pipelines.count(name)) {
    std::string known;
    for (const auto& [k, v] : t.pipelines) known += (known.empty() ? "" : ", ") + k;
    c.add(at, action, "'" + action + "' runs pipelines." + name + ", which the task does not declare (declared: " +
                          (known.empty() ? "none" : known) + ")");
  }
}

Node parse_node(crease::yaml::Checker& c, const YAML::Node& n, const Task& t) {
  Node out;
  if (n.IsScalar()) {
    out.action = n.Scalar();
    if (out.action != "pick" && out.action != "recover" && out.action != "load")
      c.add(n, out.action, "unknown action; known: pick, load, recover (or a map: sequence, repeat, if, load, pick, recover)");
    if (out.action == "pick" || out.action == "recover") {
      out.pipeline = out.action;
      check_pipeline(c, n, out.action, out.pipeline, t);
    }
    return out;
  }
  if (!n.IsMap() || n.size() == 0) {
    c.add(n, "", "a tree node is an action name or a map with one of: sequence, repeat, if, load, pick, recover");
    return out;
  }
  for (const char* action : {"pick", "recover"})
    if (n[action]) {
      // {pick: {pipeline: NAME}}: the action with another of the descriptor's pipelines;
      // {recover: {give_up_within: M}}: how near an empty door grasp a fallback target is not tried;
      // {recover: {tries_per_spot: N}}: how many door grasps one spot (give_up_within) gets;
      // {pick: {avoid_slip_spots: M}}: how near a spot where two picks slipped the selector is told to avoid.
      c.keys(n, {action}, {action}, std::string("a ") + action);
      out.action = action;
      const bool recover = std::string(action) == "recover";
      const YAML::Node a = n[action];
      if (c.keys(a, recover ? std::set<std::string>{"pipeline", "give_up_within", "tries_per_spot"} : std::set<std::string>{"pipeline", "avoid_slip_spots"}, {},
                 action)) {
        out.pipeline = c.text(a, "pipeline", false).value_or(action);
        check_pipeline(c, a["pipeline"] ? a["pipeline"] : a, action, out.pipeline, t);
        if (recover)
          if (auto v = c.real(a, "give_up_within", false)) {
            if (*v < 0 || *v > 0.2) c.add(a["give_up_within"], "give_up_within", "expected 0 to 0.2 m (0: retry)");
            out.give_up_within_m = *v;
          }
        if (recover)
          if (auto v = c.integer(a, "tries_per_spot", false)) {
            if (*v < 0 || *v > 100) c.add(a["tries_per_spot"], "tries_per_spot", "expected 0 to 100 grasps (0: no limit)");
            out.tries_per_spot = static_cast<int>(*v);
          }
        if (!recover)
          if (auto v = c.real(a, "avoid_slip_spots", false)) {
            if (*v < 0 || *v > 0.2) c.add(a["avoid_slip_spots"], "avoid_slip_spots", "expected 0 to 0.2 m (0: grasp there again)");
            out.avoid_slip_spots_m = *v;
            out.line = a["avoid_slip_spots"].Mark().line + 1;
            out.column = a["avoid_slip_spots"].Mark().column + 1;
          }
      }
      return out;
    }
  if (n["sequence"]) {
    c.keys(n, {"sequence"}, {"sequence"}, "a sequence");
    out.kind = Node::sequence;
    if (!n["sequence"].IsSequence() || n["sequence"].size() == 0) c.add(n["sequence"], "sequence", "expected a non-empty list of nodes");
    else
      for (const auto& child : n["sequence"]) out.children.push_back(parse_node(c, child, t));
  } else if (n["repeat"]) {
    c.keys(n, {"repeat"}, {"repeat"}, "a repeat");
    const YAML::Node r = n["repeat"];
    out.kind = Node::repeat;
    if (c.keys(r, {"until", "max", "do"}, {"until", "max", "do"}, "a repeat")) {
      out.condition = parse_condition(c, r, "until");
      const auto m = c.integer(r, "max");
      if (m && (*m < 1 || *m > 1000)) c.add(r["max"], "max", "expected 1 to 1000 iterations");
      out.max = static_cast<int>(m.value_or(1));
      out.children.push_back(parse_node(c, r["do"], t));
    }
  } else if (n["if"]) {
    c.keys(n, {"if", "then", "else"}, {"if", "then"}, "an if");
    out.kind = Node::branch;
    out.condition = parse_condition(c, n, "if");
    out.children.push_back(parse_node(c, n["then"], t));
    if (n["else"]) out.children.push_back(parse_node(c, n["else"], t));
  } else if (n["load"]) {
    c.keys(n, {"load"}, {"load"}, "a load");
    out.action = "load";
    if (n["load"].IsMap() && c.keys(n["load"], {"depth", "feed", "motion"}, {}, "load")) {
      out.motion = c.text(n["load"], "motion", false).value_or("planned");
      if (out.motion != "planned" && out.motion != "scripted")
        c.add(n["load"]["motion"], "motion", "unknown load motion '" + out.motion + "'; known: planned, scripted");
      out.depth_m = c.real(n["load"], "depth", false).value_or(0.2);
      if (out.depth_m < 0 || out.depth_m > 0.36) c.add(n["load"]["depth"], "depth", "expected 0 to 0.36 m (the drum's depth)");
      out.feed_m = c.real(n["load"], "feed", false).value_or(0.0);
      if (out.feed_m < 0 || out.feed_m > 0.3) c.add(n["load"]["feed"], "feed", "expected 0 to 0.3 m (the rise inside the drum)");
    } else if (!n["load"].IsNull() && !n["load"].IsMap()) {
      c.add(n["load"], "load", "expected a map (depth, feed, motion)");
    }
  } else {
    c.keys(n, {"sequence", "repeat", "if", "load", "pick", "recover"}, {}, "a tree node");
  }
  return out;
}

Task load_task(const std::string& path, const std::map<std::string, std::string>& pipeline_overrides) {
  crease::yaml::Checker c(path);
  const YAML::Node root = c.load(path);
  c.throw_if_any();
  Task t;
  t.file = path;
  c.guard([&] {
    if (!c.keys(root, {"crease", "name", "description", "world", "pipelines", "tree"}, {"crease", "name", "world", "tree"}, "the task")) return;
    if (auto v = c.text(root, "crease"); v && *v != "1") c.add(root["crease"], "crease", "unsupported task format '" + *v + "' (this crease reads 1)");
    t.name = c.text(root, "name").value_or("task");
    t.description = c.text(root, "description", false).value_or("");
    const YAML::Node w = root["world"];
    if (c.keys(w, {"bin", "machine", "seed"}, {}, "the world")) {
      if (auto s = c.integer(w, "seed", false)) t.seed = static_cast<std::uint64_t>(std::max<long long>(0, *s));
      if (const YAML::Node b = w["bin"]; b && c.keys(b, {"clothes", "stiffness", "scene"}, {}, "the bin")) {
        if (auto v = c.text(b, "scene", false)) {
          // A saved bin scene (a pick step's scene/ folder of an episode, or `crease sim --scene
          // bin`'s): the episode starts at that bin, the clothes as they lay, its camera.
          fs::path f = *v;
          if (f.is_relative()) f = fs::path(path).parent_path() / f;
          if (b["clothes"]) c.add(b["clothes"], "clothes", "a bin has a saved scene or a list of clothes, not both");
          if (!fs::exists(f / "truth.json")) c.add(b["scene"], "scene", "no saved scene (truth.json) in " + f.string());
          else
            try {
              const auto truth = crease::sim::load_truth(f.string());
              if (!truth.bin) c.add(b["scene"], "scene", f.string() + " is not a bin scene: its truth.json has no bin");
              else if (truth.cloth_names.empty()) c.add(b["scene"], "scene", f.string() + " holds no cloth");
              for (const auto& k : truth.cloth_names) t.clothes.push_back(k);
              t.bin_scene = f.string();
            } catch (const crease::Error& e) {
              c.add(b["scene"], "scene", e.what());
            }
        } else if (!b["clothes"]) c.add(b, "bin", "needs clothes (a list of cloth kinds) or a saved scene");
        else if (!b["clothes"].IsSequence() || b["clothes"].size() == 0) c.add(b["clothes"], "clothes", "expected a list of cloth kinds");
        else
          for (const auto& k : b["clothes"]) {
            try {
              crease::sim::cloth_kind(k.Scalar());
              t.clothes.push_back(k.Scalar());
            } catch (const crease::Error& e) {
              c.add(k, "clothes", e.what());
            }
          }
        t.stiffness = c.text(b, "stiffness", false).value_or("default");
      }
      if (const YAML::Node m = w["machine"]; m) {
        if (m.IsScalar()) {
          bool on = false;
          if (!crease::yaml::parse_bool(m.Scalar(), on)) c.add(m, "machine", "expected true, false or a map {hanging: CLOTH}");
          t.machine = on;
        } else if (c.keys(m, {"hanging", "scene", "door_distance", "door_below_camera", "placement_error"}, {}, "the machine")) {
          t.machine = true;
          t.hanging = c.text(m, "hanging", false).value_or("");
          if (auto v = c.text(m, "scene", false)) {
            // A saved door scene (a step's scene/ folder of an episode, or `crease sim`'s): the
            // episode starts at that door, its camera where it was.
            fs::path f = *v;
            if (f.is_relative()) f = fs::path(path).parent_path() / f;
            if (!fs::exists(f / "truth.json")) c.add(m["scene"], "scene", "no saved scene (truth.json) in " + f.string());
            else if (!t.hanging.empty()) c.add(m["scene"], "scene", "a machine has a saved scene or a hanging cloth, not both");
            t.machine_scene = f.string();
          }
          if (!t.hanging.empty()) try {
              crease::sim::cloth_kind(t.hanging);
            } catch (const crease::Error& e) {
              c.add(m["hanging"], "hanging", e.what());
            }
          if (auto v = c.real(m, "door_distance", false)) {
            if (*v < 0.2 || *v > 2.0) c.add(m["door_distance"], "door_distance", "expected 0.2-2.0 m");
            t.door_distance_m = *v;
          }
          if (auto v = c.real(m, "door_below_camera", false)) {
            if (std::abs(*v) > 1.0) c.add(m["door_below_camera"], "door_below_camera", "expected -1.0-1.0 m");
            t.door_below_camera_m = *v;
          }
          if (auto v = c.reals(m, "placement_error", 2, false)) {
            if ((*v)[0] < 0 || (*v)[0] > 0.2 || (*v)[1] < 0 || (*v)[1] > 30)
              c.add(m["placement_error"], "placement_error", "expected [metres 0-0.2, degrees 0-30]");
            t.placement_error = *v;
          }
        }
      }
      if (t.clothes.empty() && !t.machine) c.add(w, "world", "needs a bin with clothes, a machine, or both");
    }
    if (const YAML::Node p = root["pipelines"]; p) {
      // Named pipeline descriptors: `pick` and `recover` for the plain actions, any other name
      // for a tree node that asks for it ({pick: {pipeline: NAME}}).
      if (!p.IsMap()) c.add(p, "pipelines", "expected a map of name: pipeline descriptor");
      else
        for (const auto& kv : p) {
          const auto k = c.key_text(kv.first);
          if (!k) continue;
          if (!std::regex_match(*k, std::regex("[a-z][a-z0-9_]*"))) {
            c.add(kv.first, *k, "a pipeline name is lower case letters, digits and _");
            continue;
          }
          if (auto v = c.text(p, *k)) {
            fs::path f = *v;
            if (f.is_relative()) f = fs::path(path).parent_path() / f;
            if (!fs::exists(f)) c.add(p[*k], *k, "no such pipeline descriptor: " + f.string());
            t.pipelines[*k] = f.string();
            t.pipeline_marks[*k] = kv.first.Mark();
          }
        }
    }
    for (const auto& [k, v] : pipeline_overrides) {
      if (!t.pipelines.count(k)) {
        std::string known;
        for (const auto& [name, f] : t.pipelines) known += (known.empty() ? "" : ", ") + name;
        throw UsageError("--pipeline " + k + "=...: the task declares no pipeline '" + k + "' (declared: " + known + ")");
      }
      t.pipelines[k] = v;
    }
    t.tree = parse_node(c, root["tree"], t);
    // A declared pipeline no node runs is a typo or a forgotten branch (strict, as unknown keys).
    std::set<std::string> used;
    std::function<void(const Node&)> collect = [&](const Node& n) {
      if (!n.pipeline.empty()) used.insert(n.pipeline);
      for (const auto& ch : n.children) collect(ch);
    };
    collect(t.tree);
    for (const auto& [k, m] : t.pipeline_marks)
      if (!used.count(k)) c.add_at(path, m, k, "pipelines." + k + " is run by no node of the tree");
  });
  c.throw_if_any();
  return t;
}

// ------------------------------------------------------------------ one episode
struct Blackboard {
  bool bin_empty = false, nothing_hangs = false;
  bool slipped = false;  // the last pick's cloth slipped out of the jaws
  bool gave_up = false;  // the last recover step's target is where a door grasp closed on nothing
  bool door_slipped = false;  // the last recover step's pinch slipped out of the jaws
  std::vector<std::string> holding;
  std::vector<int> held_nodes;  // where the gripper holds each cloth (node index), -1 unknown
};

struct Step {
  int index = 0;
  std::string action, pipeline, status, outcome, detail;
  double simulated_s = 0, wall_s = 0;
  std::string dir;
  int looks = 0;              // how often the arm moved the camera for the step's view (look_again)
  bool look_refused = false;  // a look the arm could not reach
  int avoided_spots = 0;      // pick: spots where two picks slipped, passed to the selector to avoid
  json record;
};

class Episode {
 public:
  Episode(const Task& task, std::uint64_t seed, const std::vector<std::string>& clothes, const std::string& out, bool quiet)
      : task_(task), seed_(seed), out_(out), quiet_(quiet),
        sensor_(crease::picoflexx::Intrinsics{}, crease::picoflexx::NoiseModel{}, crease::picoflexx::use_case("MODE_9_5FPS_2000")) {
    if (!task.bin_scene.empty()) {
      bin_ = crease::sim::load_truth(task.bin_scene);
      clothes_ = bin_->cloth_names;
    } else if (!clothes.empty()) {
      crease::sim::SceneSpec spec;
      spec.kind = crease::sim::SceneKind::bin;
      spec.cloths = clothes;
      spec.stiffness = task.stiffness;
      spec.seed = seed;
      bin_ = crease::sim::World::generate(spec)->truth();
      clothes_ = clothes;
    }
    if (!task.hanging.empty()) {
      crease::sim::SceneSpec spec;
      spec.kind = crease::sim::SceneKind::drum;
      spec.cloths = {task.hanging};
      spec.stiffness = task.stiffness;
      spec.seed = seed;
      machine_ = crease::sim::World::generate(spec)->truth();
      clothes_.push_back(task.hanging);
      loaded_ = 1;  // already at the machine, partly in
    } else if (!task.machine_scene.empty()) {
      machine_ = crease::sim::load_truth(task.machine_scene);
      if (!machine_->machine) throw crease::InputError("'" + task.machine_scene + "' is not a door scene: its truth.json has no machine");
      for (const auto& name : machine_->cloth_names) clothes_.push_back(name);
      loaded_ = static_cast<int>(machine_->cloth_names.size());
    } else if (task.machine) {
      machine_ = crease::sim::empty_machine(seed);
    }
    if (machine_) place_door_camera(*machine_);
  }

  // The camera the robot looks at the door with. A machine scene on its own views the door from
  // a pose drawn around a nominal one (+-10 cm, +-15 deg: the registration's test); in a task the
  // robot stands where the cell puts it and looks from its door observation pose, so the camera
  // is that pose's forward kinematics and hand-eye, and the machine stands `door_distance` ahead
  // of it, its front facing the robot, within the placement error. Without that the arm plans
  // from its door pose toward a machine that may lie 10 cm and 15 deg off what it was designed
  // to reach (the loop's recovery grasps stalled at full elbow extension).
  void place_door_camera(crease::sim::Truth& m) {
    if (!task_.pipelines.count("recover") || !m.machine) return;
    const crease::PipelineSpec spec = crease::load_pipeline(task_.pipelines.at("recover"), crease::Registry::instance(), {std::string("/dev/null")});
    if (!spec.robot.loaded) return;  // no robot: the scene's own view
    const std::shared_ptr<crease::Robot> robot = spec.robot.loaded->create_robot();
    robot->configure(spec.robot.params);
    const Eigen::Isometry3d X_BC = robot->arm().forward(robot->door_observation_joints()) * robot->hand_eye();
    const Eigen::Vector3d c_B = X_BC.translation(), axis = X_BC.linear().col(2);
    Eigen::Vector3d heading(axis.x(), axis.y(), 0);
    if (heading.norm() < 1e-6) throw crease::Error("the door observation pose looks straight up or down: no heading to place the machine on");
    heading.normalize();
    const Eigen::Vector3d opening_B = c_B + heading * task_.door_distance_m - Eigen::Vector3d::UnitZ() * task_.door_below_camera_m;
    // Base to world: the heading onto the machine's inward normal (-front_normal), up onto up.
    const Eigen::Vector3d in_W = -m.machine->front_normal_W;
    const double yaw = std::atan2(in_W.y(), in_W.x()) - std::atan2(heading.y(), heading.x());
    std::mt19937_64 gen(seed_ * 0x9E3779B97F4A7C15ull + 0xD00Dull);
    auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * std::uniform_real_distribution<double>(0.0, 1.0)(gen); };
    const double e = task_.placement_error[0], deg = task_.placement_error[1] * M_PI / 180.0;
    Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
    X_WB.linear() = Eigen::AngleAxisd(yaw + uniform(-deg, deg), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X_WB.translation() = m.machine->opening_centre_W - X_WB.linear() * opening_B +
                         Eigen::Vector3d(uniform(-e, e), uniform(-e, e), uniform(-e, e));
    if (!task_.machine_scene.empty()) X_WB = m.X_WC * X_BC.inverse();  // a saved scene: its camera, the robot under it
    else m.X_WC = X_WB * X_BC;
    robot_ = robot;
    X_WB_ = X_WB;
  }

  json run() {
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = tick(task_.tree);
    json e;
    e["seed"] = seed_;
    e["clothes"] = clothes_;
    e["tree_result"] = ok ? "success" : "failure";
    int picks = 0, single = 0, multi = 0, recoveries = 0, recovered = 0;
    std::map<std::string, int> failures;
    for (const auto& s : steps_) {
      if (s.action == "pick" && s.status == "grasped") {
        ++picks;
        if (s.outcome == "single") ++single;
        else if (s.outcome == "multi") ++multi;
        else ++failures["pick: " + s.outcome];
      } else if (s.action == "pick" && s.status != "bin_empty") {
        ++failures["pick: " + s.status];
      } else if (s.action == "recover" && s.status == "grasped") {
        ++recoveries;
        if (s.outcome == "pushed_in") ++recovered;
        else ++failures["recover: " + s.outcome];
      } else if (s.action == "recover" && s.status != "nothing_to_recover") {
        ++failures["recover: " + s.status];
      }
    }
    int attempts = 0;  // every pick the robot tried, executed or refused by its perception
    for (const auto& s : steps_) attempts += s.action == "pick" && s.status != "bin_empty";
    e["bin_grasps"] = picks;
    e["bin_attempts"] = attempts;
    e["single_picks"] = single;
    e["multi_picks"] = multi;
    e["recovery_grasps"] = recoveries;
    e["recovery_successes"] = recovered;
    e["failures"] = failures;
    const int left_in_bin = bin_ ? static_cast<int>(bin_->cloth_names.size()) : 0;
    // Out of the door: still hanging from it (recovery's job), or slid out onto the floor in front
    // of the machine (lost: no door view shows it, and the paper's robot would not pick it up).
    int hanging = 0, on_floor = 0;
    if (machine_) {
      const auto f = crease::sim::hanging_fractions(*machine_);
      for (std::size_t i = 0; i < f.size(); ++i) {
        if (f[i] <= 0.02) continue;
        std::vector<double> z;
        for (const auto& p : machine_->cloth_nodes[i])
          if ((p - machine_->machine->opening_centre_W).dot(machine_->machine->front_normal_W) > 0.005) z.push_back(p.z());
        std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
        const bool floor = !z.empty() && z[z.size() / 2] < 0.10;  // the ground's top is z = 0
        (floor ? on_floor : hanging) += 1;
      }
    }
    // The simulation's own soundness: cloth deeper than Bullet's contact holds it in the
    // machine's solid parts (the panel, the cabinet under the drum) is a leak, not a load; the
    // world keeps it out, this shows it did.
    int in_solid = 0;
    if (machine_)
      for (const auto& cloth : machine_->cloth_nodes)
        for (const auto& p : cloth) in_solid += crease::sim::machine_solid_depth(*machine_->machine, p) >= crease::sim::kMachineContactTolerance_m ? 1 : 0;
    e["nodes_in_machine_solid"] = in_solid;
    // How deep the arm carried each cloth (planned loads): the task asks, the arm's reach decides.
    json load_depths = json::array();
    for (const auto& s : steps_)
      if (s.action == "load" && s.record.contains("loads"))
        for (const auto& l : s.record["loads"])
          if (l.contains("arm") && l["arm"].contains("depth_reached_m")) load_depths.push_back(l["arm"]["depth_reached_m"]);
    e["load_depths_reached_m"] = load_depths;
    e["left_in_bin"] = left_in_bin;
    e["left_in_bin_clothes"] = bin_ ? bin_->cloth_names : std::vector<std::string>{};
    e["dropped"] = dropped_;
    e["hanging_out"] = hanging;
    e["on_floor"] = on_floor;
    e["loaded"] = loaded_;
    const int n = static_cast<int>(clothes_.size());
    e["complete"] = left_in_bin == 0 && hanging == 0 && on_floor == 0 && in_solid == 0 && dropped_.empty() && (!task_.machine || loaded_ == n);
    const int grasps = picks + recoveries;
    e["grasps"] = grasps;
    e["grasps_per_cloth"] = n > 0 ? static_cast<double>(grasps) / n : 0.0;
    double sim_s = 0;
    for (const auto& s : steps_) sim_s += s.simulated_s;
    e["simulated_s"] = sim_s;
    e["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    e["steps"] = json::array();
    for (const auto& s : steps_) e["steps"].push_back(s.record);
    write_strip();
    std::ofstream(out_ + "/episode.json") << e.dump(2) << "\n";
    return e;
  }

 private:
  bool condition(const std::vector<std::string>& any) const {
    for (const auto& c : any) {
      if (c == "bin_empty" ? bb_.bin_empty
          : c == "nothing_hangs" ? bb_.nothing_hangs
          : c == "holding" ? !bb_.holding.empty()
          : c == "slipped" ? bb_.slipped
          : c == "door_slipped" ? bb_.door_slipped
          : c == "gave_up" ? bb_.gave_up
          : throw crease::Error("unknown condition " + c))
        return true;
    }
    return false;
  }

  bool tick(const Node& n) {
    switch (n.kind) {
      case Node::sequence:
        for (const auto& c : n.children)
          if (!tick(c)) return false;
        return true;
      case Node::repeat:
        for (int i = 0; i < n.max; ++i) {
          if (condition(n.condition)) return true;
          tick(n.children[0]);
        }
        return condition(n.condition);
      case Node::branch:
        if (condition(n.condition)) return tick(n.children[0]);
        return n.children.size() > 1 ? tick(n.children[1]) : true;
      case Node::act:
        if (n.action == "pick") return pick(n.pipeline, n.avoid_slip_spots_m);
        if (n.action == "recover") return recover(n.pipeline, n.give_up_within_m, n.tries_per_spot);
        return load(n.depth_m, n.feed_m, n.motion);
    }
    return false;
  }

  // Renders `scene`, runs the pipeline on it, writes the step's folder. Returns the frame.
  // The camera of a task's step: the view the task rendered of its own scene and, when a stage
  // asks to look again (the door registration, when the band under the door is out of view), the
  // same scene rendered from where the arm moves the camera: the observation pose moved by the
  // request, if the arm reaches it (rehearsed on a simulated copy). A file source cannot move,
  // and the step would look three times from the same place (the 0.40 m cell of session 22).
  class TaskCamera final : public crease::Source {
   public:
    TaskCamera(const crease::picoflexx::Sensor& sensor, crease::sim::Truth scene, std::string dir, std::uint64_t noise_seed,
               std::shared_ptr<const crease::Robot> robot, crease::robot::Vector q_observe)
        : sensor_(sensor), scene_(std::move(scene)), dir_(std::move(dir)), seed_(noise_seed), robot_(std::move(robot)), q_observe_(std::move(q_observe)) {}
    void configure(const crease::ParamValues&) override {}
    bool next(crease::Cloud& cloud) override {
      if (read_) return false;
      read_ = true;
      cloud = read(dir_);
      return true;
    }
    bool look_again(const Eigen::Isometry3d& X_SN, crease::Cloud& cloud) override {
      const Eigen::Isometry3d X_moved = X_moved_ * X_SN;
      if (robot_) {  // the arm must get the camera there: the endpoint that puts the camera at the moved view
        const Eigen::Isometry3d X_EC = robot_->hand_eye();
        const Eigen::Isometry3d goal = robot_->arm().forward(q_observe_) * X_EC * X_moved * X_EC.inverse();
        crease::robot::SimulatedArm rehearsal(robot_->arm(), q_observe_, 1.0 / robot_->driver(q_observe_)->period_s());
        const auto controller = crease::control::default_controller();
        if (!crease::control::reach(rehearsal, goal, &controller, crease::control::Method::task_priority).reached) {
          refused_ = true;
          return false;
        }
      }
      X_moved_ = X_moved;
      ++looks_;
      crease::sim::Truth view = scene_;
      view.X_WC = scene_.X_WC * X_moved_;
      const std::string dir = dir_ + "/look" + std::to_string(looks_);
      fs::create_directories(dir);
      crease::io::write_pcd(dir + "/cloud.pcd", crease::picoflexx::render_truth(sensor_, view, seed_ + 7777u * static_cast<std::uint64_t>(looks_)), true);
      crease::sim::save_truth(dir, view, {});
      cloud = read(dir);
      return true;
    }
    std::string frame_name() const override { return "scene"; }
    std::optional<crease::SceneRef> scene() const override { return crease::SceneRef{"", looks_ ? dir_ + "/look" + std::to_string(looks_) : dir_}; }
    // The camera of the last view in the world, and how often it moved / was refused.
    Eigen::Isometry3d X_WC() const { return scene_.X_WC * X_moved_; }
    int looks() const { return looks_; }
    bool refused() const { return refused_; }

   private:
    // As the file source reads a `crease sim` scene folder: the cloud, the camera pose as X_WS.
    crease::Cloud read(const std::string& dir) const {
      crease::Cloud c = crease::io::read_cloud(dir + "/cloud.pcd");
      c.X_WS = scene_.X_WC * X_moved_;
      return c;
    }
    const crease::picoflexx::Sensor& sensor_;
    crease::sim::Truth scene_;
    std::string dir_;
    std::uint64_t seed_;
    std::shared_ptr<const crease::Robot> robot_;
    crease::robot::Vector q_observe_;
    Eigen::Isometry3d X_moved_ = Eigen::Isometry3d::Identity();
    int looks_ = 0;
    bool read_ = false, refused_ = false;
  };

  struct Perceived {
    crease::Frame frame;
    crease::PipelineSpec spec;
    std::shared_ptr<crease::Pipeline> pipeline;
    crease::Cloud cloud;  // the last view's
    std::string dir;
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  // its camera in the world
    int looks = 0;         // how often the arm moved the camera for it
    bool look_refused = false;  // a look the arm could not reach
  };
  // `which` is the action (its views draw from that action's noise stream, whatever pipeline
  // runs on them); `pipeline` the descriptor's pipeline to run.
  // `avoid`: spots (world) the pipeline's selectors that declare `avoid_points` rank last, within
  // `avoid_within` (m).
  Perceived perceive(const std::string& which, const std::string& pipeline, const crease::sim::Truth& scene, Step& step,
                     const std::vector<Eigen::Vector3d>& avoid = {}, double avoid_within = 0) {
    Perceived p;
    char name[64];
    std::snprintf(name, sizeof name, "step_%02d_%s", step.index, which == "pick" ? "pick" : "recover");
    p.dir = out_ + "/" + name;
    const std::string scene_dir = p.dir + "/scene";
    fs::create_directories(scene_dir);
    // Each action draws from its own stream (the n-th view of the bin, the n-th of the door), not
    // from the step number: two variants of the door step then see the same bin views, grasp the
    // same way there, and differ only where the door step does (paired comparisons).
    const int nth = ++views_[which];
    p.cloud = crease::picoflexx::render_truth(sensor_, scene, seed_ * 1000 + (which == "pick" ? 0u : 500u) + static_cast<std::uint64_t>(nth));
    crease::io::write_pcd(scene_dir + "/cloud.pcd", p.cloud, true);
    crease::sim::save_truth(scene_dir, scene, {});
    crease::LoadOptions o;
    o.input_override = scene_dir + "/cloud.pcd";  // the descriptor's frame keys; the camera below reads it
    p.spec = crease::load_pipeline(task_.pipelines.at(pipeline), crease::Registry::instance(), o);
    // A judge stage would grasp a second time: the task executes the grasp in its own world.
    p.spec.stages.erase(std::remove_if(p.spec.stages.begin(), p.spec.stages.end(),
                                       [](const crease::StageSpec& st) { return st.loaded->info.kind == crease::PluginKind::judge; }),
                        p.spec.stages.end());
    if (!avoid.empty()) {
      std::vector<double> xyz;
      for (const auto& a : avoid) xyz.insert(xyz.end(), {a.x(), a.y(), a.z()});
      for (auto& st : p.spec.stages)
        if (takes_avoid_points(st)) {
          st.params.set("avoid_points", xyz);
          st.params.set("avoid_within", avoid_within);
        }
    }
    std::shared_ptr<const crease::Robot> robot;
    crease::robot::Vector q_observe;
    if (p.spec.robot.loaded) {
      auto r = p.spec.robot.loaded->create_robot();
      r->configure(p.spec.robot.params);
      q_observe = which == "pick" ? r->observation_joints() : r->door_observation_joints();
      robot = std::move(r);
    }
    const std::uint64_t noise = seed_ * 1000 + (which == "pick" ? 0u : 500u) + static_cast<std::uint64_t>(nth);
    auto camera = std::make_shared<TaskCamera>(sensor_, scene, scene_dir, noise, robot, q_observe);
    p.pipeline = std::make_shared<crease::Pipeline>(p.spec, camera);
    if (!p.pipeline->next(p.frame)) throw crease::Error("the pipeline read no frame from " + scene_dir);
    p.pipeline->process(p.frame, p.dir);
    p.X_WC = camera->X_WC();
    p.looks = camera->looks();
    p.look_refused = camera->refused();
    step.looks = p.looks;
    step.look_refused = p.look_refused;
    if (p.looks > 0) p.cloud = p.frame.get<crease::Cloud>(p.spec.source.id + ".cloud");
    std::ofstream(p.dir + "/result.json") << crease::frame_result_json(p.frame, p.spec).dump(2) << "\n";
    step.dir = p.dir;
    return p;
  }

  // The grasp and the planner's jaw-tip path of a perceived frame, in the world.
  bool grasp_in_world(const Perceived& p, const crease::sim::Truth& scene, crease::GraspPose& pose_W,
                      crease::sim::JudgeParams& params) const {
    if (p.spec.grasp_key.empty() || !p.frame.has(p.spec.grasp_key)) return false;
    const auto& g = p.frame.get<crease::GraspPose>(p.spec.grasp_key);
    (void)scene;
    pose_W.position = p.X_WC * g.position;  // the camera of the view the grasp was found in (it may have moved)
    pose_W.rotation = p.X_WC.rotation() * g.rotation;
    if (const crease::Robot* robot = p.pipeline->hardware().robot) {
      const auto& G = robot->gripper();
      params.gripper.finger_length_m = G.finger_length_m;
      params.gripper.pad_width_m = G.pad_width_m;
      params.gripper.finger_thickness_m = G.finger_thickness_m;
      params.gripper.open_gap_m = G.open_gap_m;
      params.gripper.closed_gap_m = G.closed_gap_m;
      params.lift_height_m = robot->lift_height_m();
    }
    for (const auto& st : p.spec.stages)
      if (st.loaded->info.kind == crease::PluginKind::planner) {
        const std::string key = st.id + ".tip_path";
        if (!p.frame.has(key)) continue;
        for (const auto& q : p.frame.get<crease::PoseList>(key).poses) params.tip_path_after_close.push_back(p.X_WC * q.position);
        params.path_dt_s = 0.01;
        // The descent ends as the planner planned it: how hard the tips press, how far past.
        if (p.frame.has(st.id + ".execution")) {
          const auto& report = p.frame.get<crease::Report>(st.id + ".execution");
          if (const double* f = report.number("press_force_N")) params.descent_force_limit_N = *f;
          if (const double* d = report.number("depth_below_target_m")) params.depth_below_target_m = *d;
        }
      }
    return true;
  }

  void say(const Step& s) {
    if (quiet_) return;
    const std::string action = s.pipeline.empty() || s.pipeline == s.action ? s.action : s.action + " (" + s.pipeline + ")";
    std::printf("  [seed %llu] step %2d %-7s %-18s %s\n", static_cast<unsigned long long>(seed_), s.index, action.c_str(),
                (s.status + (s.outcome.empty() ? "" : "/" + s.outcome)).c_str(),
                (s.looks > 0 ? "(looked again " + std::to_string(s.looks) + "x) " + s.detail : s.detail).c_str());
    std::fflush(stdout);
  }

  void record(Step& s, const crease::sim::JudgeOutcome* o) {
    s.record = {{"step", s.index}, {"action", s.action}, {"status", s.status}, {"outcome", s.outcome}, {"detail", s.detail},
                {"simulated_s", s.simulated_s}, {"folder", fs::path(s.dir).filename().string()}};
    if (!s.pipeline.empty()) s.record["pipeline"] = s.pipeline;
    if (s.looks > 0) s.record["looks"] = s.looks;
    if (s.look_refused) s.record["look_refused"] = true;
    if (s.avoided_spots > 0) s.record["avoided_slip_spots"] = s.avoided_spots;
    if (o) {
      s.record["judge"] = {{"success", o->success}, {"reason", o->reason}, {"anchored_nodes", o->anchored_nodes},
                           {"pinched_layers", o->pinched_layers}, {"slipped", o->slipped}, {"grasped_cloth", o->grasped_cloth},
                           {"pinch_bite", o->pinch_face_on}, {"descent_force_N", o->descent_force_N}, {"tip_height_m", o->tip_height_m}};
      s.record["judge"]["pinch_from_edge_m"] = std::isfinite(o->pinch_from_edge_m) ? json(o->pinch_from_edge_m) : json(nullptr);
      if (o->task == "recovery" && o->anchored_nodes > 0)
        for (const auto& [k, v] : {std::pair<const char*, double>{"inside_before", o->inside_before}, {"outside_before", o->outside_before},
                                   {"inside_at_release", o->inside_at_release}, {"inside_after", o->inside_after},
                                   {"outside_after", o->outside_after}})
          s.record["judge"][k] = v;
    }
    steps_.push_back(s);
    say(s);
  }

  // One bin step: look, grasp, lift. With `avoid_slip_spots` > 0, the spots where two picks of
  // the episode slipped within that distance of each other go to the selector to rank last: the
  // bin looks the same after a slip, so the pick aims at the same wave again, and after the firm
  // retry slipped there too it seldom holds (seed 415: five slips in a row within 11 mm;
  // docs/09, "Where two picks slipped").
  bool pick(const std::string& pipeline, double avoid_slip_spots_m) {
    Step s;
    s.index = ++step_count_;
    s.action = "pick";
    s.pipeline = pipeline;
    if (!bin_) throw crease::Error("'pick' with no bin in the world");
    bb_.slipped = false;
    const std::vector<Eigen::Vector3d> avoid = avoid_slip_spots_m > 0 ? slip_spots_ : std::vector<Eigen::Vector3d>{};
    s.avoided_spots = static_cast<int>(avoid.size());
    auto p = perceive("pick", pipeline, *bin_, s, avoid, avoid_slip_spots_m);
    frames_.push_back(view_of(p, s.index, "pick"));
    if (p.frame.status != "ok") {
      // An empty bin, as the bin pipeline's segmenter sees it, ends the picking.
      const bool empty = p.frame.status == "nothing_to_grasp" && !p.frame.ended_by.empty() && [&] {
        for (const auto& st : p.spec.stages)
          if (st.id == p.frame.ended_by) return st.loaded->info.kind == crease::PluginKind::segmenter;
        return false;
      }();
      bb_.bin_empty = empty;
      s.status = empty ? "bin_empty" : p.frame.status;
      frames_.back().outcome = s.status;
      s.detail = p.frame.reason;
      record(s, nullptr);
      return false;
    }
    crease::GraspPose pose_W;
    crease::sim::JudgeParams params;
    if (!grasp_in_world(p, *bin_, pose_W, params)) {
      s.status = "no_grasp";
      record(s, nullptr);
      return false;
    }
    const auto o = crease::sim::judge_grasp(*bin_, pose_W, params);
    const auto u = crease::sim::bin_after_grasp(*bin_, o, "pick" + std::to_string(s.index));
    bin_ = u.scene;
    s.status = "grasped";
    s.simulated_s = o.simulated_s;
    s.outcome = u.lifted.empty() ? (o.anchored_nodes == 0 ? "empty_grasp" : o.slipped ? "slipped" : "not_lifted")
                                 : u.lifted.size() == 1 ? "single" : "multi";
    for (const auto& d : u.dropped) dropped_.push_back(d);
    std::string lifted;
    for (const auto& c : u.lifted) lifted += (lifted.empty() ? "" : "+") + c;
    s.detail = u.lifted.empty() ? o.reason : "lifted " + lifted + "; " + std::to_string(bin_->cloth_names.size()) + " left in the bin";
    if (!u.dropped.empty()) s.detail += "; " + std::to_string(u.dropped.size()) + " fell out of the bin";
    bb_.holding = u.lifted;
    bb_.held_nodes = u.held_nodes;
    bb_.slipped = u.lifted.empty() && o.slipped;
    bb_.bin_empty = false;
    if (bb_.slipped) {
      // A spot is where two slipped picks lie within 3 cm (the firm retry's own scatter is under
      // 12 mm); kept once.
      constexpr double same_spot_m = 0.03;
      const Eigen::Vector3d at = pose_W.position;
      const bool again = std::any_of(slipped_picks_.begin(), slipped_picks_.end(), [&](const Eigen::Vector3d& q) { return (q - at).norm() < same_spot_m; });
      const bool known = std::any_of(slip_spots_.begin(), slip_spots_.end(), [&](const Eigen::Vector3d& q) { return (q - at).norm() < same_spot_m; });
      if (again && !known) slip_spots_.push_back(at);
      slipped_picks_.push_back(at);
    }
    record(s, &o);
    frames_.back().outcome = s.outcome;
    return !u.lifted.empty();
  }

  // The load planned on the robot's arm, from the door observation pose: the tips above the door
  // (the cloth hangs clear of the ground, as the scripted load holds it), 10 cm in front of the
  // opening, `depth` past the front 6 cm under the axis, then `feed` up inside the drum; the hand
  // level, pointing into the drum. The arm rehearses it on a simulated copy (the controller is
  // deterministic) and takes the deepest load, in 2 cm steps from `depth`, whose way-points into
  // the drum it reaches: at full stretch it could not rise for the feed. Way-points still beyond
  // reach are tracked as far as the arm goes (control::track_waypoints). Returns the jaw tips'
  // path in the world (one point per control period, from above the door on) and fills `record`
  // with what the arm reached.
  std::vector<Eigen::Vector3d> plan_load(const std::string& cloth, double depth, double feed, double* dt, json& record) const {
    const auto& m = *machine_->machine;
    const crease::robot::ArmModel& arm = robot_->arm();
    const double tip = robot_->gripper().finger_length_m;
    const Eigen::Isometry3d X_BW = X_WB_.inverse();
    const Eigen::Vector3d O = X_BW * m.opening_centre_W, in = X_BW.linear() * -m.front_normal_W, up = Eigen::Vector3d::UnitZ();
    Eigen::Vector3d in_level = in - in.dot(up) * up;
    in_level.normalize();
    Eigen::Matrix3d R;  // endpoint frame: z = approach (into the drum), y = closing (level), x = y cross z
    R.col(2) = in_level;
    R.col(1) = up.cross(in_level).normalized();
    R.col(0) = R.col(1).cross(R.col(2));
    auto at = [&](const Eigen::Vector3d& tips) {
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.linear() = R;
      X.translation() = tips - R.col(2) * tip;
      return X;
    };
    const double ground_B = (X_BW * Eigen::Vector3d(0, 0, m.opening_centre_W.z() + m.cabinet_bottom_m)).z();
    const double hang = std::max(O.z() + 0.12, ground_B + crease::sim::cloth_kind(cloth).length_m + 0.03);
    const Eigen::Vector3d above = O - in_level * 0.15 + up * (hang - O.z());
    const Eigen::Vector3d front = O - in_level * 0.10 + up * 0.01;
    auto waypoints_at = [&](double d, double rise) {
      const Eigen::Vector3d deep = O + in_level * (m.panel_thickness_m + d) - up * 0.06;
      std::vector<std::pair<std::string, Eigen::Isometry3d>> w = {{"above_door", at(above)}, {"front", at(front)}, {"in", at(deep)}};
      if (rise > 0) w.push_back({"feed", at(deep + up * std::max(0.0, std::min(rise, O.z() + m.drum_radius_m - 0.06 - deep.z())))});
      return w;
    };
    // The arm's links from the elbow on, against the door ring's bore: where a link is past the
    // ring's outer face, how far it keeps from the bore, less its own radius (the arm is not a
    // collision body of the cloth world; this is the planner's check).
    const double link_radius = 0.05;  // Baxter's forearm and wrist with the camera mount, about 10 cm across
    auto ring_clearance = [&](const crease::control::TrackedMotion& t, std::size_t from) {
      double c = 1e9;
      for (std::size_t i = from; i < t.joints.size(); i += 5) {
        const auto frames = arm.frames(t.joints[i]);
        for (std::size_t k = static_cast<std::size_t>(arm.elbow_joint); k + 1 < frames.size(); ++k)
          for (double u = 0; u <= 1.0 + 1e-9; u += 0.1) {
            const Eigen::Vector3d p = frames[k].translation() + u * (frames[k + 1].translation() - frames[k].translation());
            const double d = (p - O).dot(in);
            if (d < -m.lip_depth_m) continue;
            c = std::min(c, m.opening_radius_m - link_radius - (p - O - d * in).norm());
          }
      }
      return c;
    };
    const auto controller = crease::control::default_controller();
    const crease::robot::Vector q0 = robot_->door_observation_joints();
    const auto driver = robot_->driver(q0);
    // Rehearsed (the controller is deterministic) on a simulated copy: the deepest load, then the
    // highest rise, in 2 cm and 4 cm steps, whose way-points into the drum the arm reaches with its
    // links clear of the ring's bore. None: the shallowest, tracked as far as it goes.
    double planned = 0, rise = 0;
    bool found = false;
    for (double d = depth; d > -1e-9 && !found; d -= 0.02)
      for (double r = feed; r > -1e-9 && !found; r -= 0.04) {
        crease::robot::SimulatedArm rehearsal(arm, q0, 1.0 / driver->period_s());
        const auto t = crease::control::track_waypoints(rehearsal, waypoints_at(std::max(0.0, d), std::max(0.0, r)), controller);
        if (std::all_of(t.waypoints.begin() + 1, t.waypoints.end(), [](const auto& w) { return w.reached; }) &&
            ring_clearance(t, t.waypoints.front().end_index) >= 0) {
          planned = std::max(0.0, d), rise = std::max(0.0, r), found = true;
        }
      }
    const auto motion = crease::control::track_waypoints(*driver, waypoints_at(planned, rise), controller);
    *dt = motion.period_s;
    std::vector<Eigen::Vector3d> path;
    double depth_reached = -1e9;
    const std::size_t from = motion.waypoints.front().end_index;
    for (std::size_t i = from; i < motion.endpoint.size(); ++i) {
      const Eigen::Vector3d t_B = motion.endpoint[i].translation() + motion.endpoint[i].linear().col(2) * tip;
      path.push_back(X_WB_ * t_B);
      depth_reached = std::max(depth_reached, (t_B - O).dot(in) - m.panel_thickness_m);
    }
    const double clearance = ring_clearance(motion, from);
    json wps = json::array();
    for (const auto& w : motion.waypoints)
      wps.push_back({{"name", w.name}, {"reached", w.reached}, {"beyond_reach", w.clipped}, {"short_m", w.position_error_m}});
    record = {{"motion", "planned"}, {"depth_asked_m", depth}, {"depth_planned_m", planned}, {"feed_asked_m", feed},
              {"feed_planned_m", rise}, {"found", found}, {"depth_reached_m", depth_reached}, {"waypoints", wps},
              {"arm_ring_clearance_m", clearance}, {"complete", motion.complete}};
    return path;
  }

  bool load(double depth, double feed, const std::string& motion) {
    Step s;
    s.index = ++step_count_;
    s.action = "load";
    if (bb_.holding.empty()) {
      s.status = "nothing_held";
      record(s, nullptr);
      return false;
    }
    if (!machine_) {  // no machine: the cloth is put aside (suite b)
      s.status = "put_aside";
      loaded_ += static_cast<int>(bb_.holding.size());
      bb_.holding.clear();
      bb_.held_nodes.clear();
      record(s, nullptr);
      return true;
    }
    std::string detail;
    nlohmann::json loads = nlohmann::json::array();
    for (std::size_t k = 0; k < bb_.holding.size(); ++k) {
      const std::string& cloth = bb_.holding[k];
      const int held = k < bb_.held_nodes.size() ? bb_.held_nodes[k] : -1;
      json arm_record = {{"motion", "scripted"}, {"depth_asked_m", depth}};
      const std::string state = "load" + std::to_string(s.index);
      const std::uint64_t load_seed = seed_ * 7919 + static_cast<std::uint64_t>(++loads_);
      crease::sim::LoadUpdate u;
      if (motion == "planned" && robot_) {
        double dt = 0;
        const auto path = plan_load(cloth, depth, feed, &dt, arm_record);
        u = crease::sim::load_along_path(*machine_, cloth, path, dt, state, held);
      } else {
        if (motion == "planned")
          throw crease::Error("load: a planned load needs a robot (the recover pipeline's `robot:`); say `motion: scripted` to move the cloth without one");
        u = crease::sim::load_into_machine(*machine_, cloth, depth, load_seed, state, held, feed);
      }
      machine_ = u.scene;
      s.simulated_s += u.simulated_s + 4.0;  // + the carry from the bin to the door (about 1 m at 0.25 m/s)
      char text[160];
      std::snprintf(text, sizeof text, "%s%s: %.0f%% inside, %.0f%% hanging out", detail.empty() ? "" : "; ", cloth.c_str(), 100 * u.inside,
                    100 * u.hanging);
      detail += text;
      ++loaded_;
      // Where the bin grasp held it on the sheet: the load's outcome depends on it (docs/09, "What
      // a load motion cannot fix: the hold").
      nlohmann::json load = {{"cloth", cloth}, {"held_node", held}, {"inside", u.inside}, {"hanging", u.hanging}, {"arm", arm_record}};
      if (held >= 0) {
        const auto at = crease::sim::sheet_point(crease::sim::cloth_kind(cloth), held);
        load["hold_from_edge_m"] = at.from_edge_m;
        load["hold_farthest_corner_m"] = at.farthest_corner_m;
      }
      loads.push_back(std::move(load));
    }
    bb_.holding.clear();
    bb_.held_nodes.clear();
    bb_.nothing_hangs = false;  // unknown until the door is looked at
    bb_.gave_up = false;
    bb_.door_slipped = false;
    s.status = "released";
    s.detail = detail;
    s.dir = out_;
    record(s, nullptr);
    steps_.back().record["loads"] = std::move(loads);
    return true;
  }

  // One door step: look, and push in what hangs out. A fallback target (no wrinkle to pinch)
  // within `give_up_within` of a fallback grasp of this episode whose jaws closed on nothing is
  // not grasped: cloth lying flat on the front gives the jaws nothing there, and the same view
  // gives the same target (seed 374: nine empty grasps on jeans flat on the panel; docs/09, "A
  // door grasp that closed on nothing"). The step gives up and says where. Any target within
  // `give_up_within` of `tries_per_spot` earlier door grasps of the episode is not grasped either:
  // the view still shows cloth out of place where they went, so they did not change it (seed 423
  // in the 0.32 m cell: six grasps within 12 mm on a flap in the ring's bore, none pushed it in;
  // docs/09, "Tries per spot").
  bool recover(const std::string& pipeline, double give_up_within_m, int tries_per_spot) {
    Step s;
    s.index = ++step_count_;
    s.action = "recover";
    s.pipeline = pipeline;
    bb_.gave_up = false;
    bb_.door_slipped = false;
    if (!machine_) throw crease::Error("'recover' with no machine in the world");
    auto p = perceive("recover", pipeline, *machine_, s);
    frames_.push_back(view_of(p, s.index, "recover"));
    if (p.frame.status == "nothing_to_recover") {
      bb_.nothing_hangs = true;
      s.status = "nothing_to_recover";
      frames_.back().outcome = "nothing hangs";
      s.detail = p.frame.reason;
      record(s, nullptr);
      return true;
    }
    if (p.frame.status != "ok") {
      s.status = p.frame.status;
      s.detail = p.frame.reason;
      frames_.back().outcome = s.status;
      record(s, nullptr);
      return false;
    }
    crease::GraspPose pose_W;
    crease::sim::JudgeParams params;
    if (!grasp_in_world(p, *machine_, pose_W, params)) {
      s.status = "no_grasp";
      record(s, nullptr);
      return false;
    }
    const bool fallback = !p.frame.fallback_stage.empty();
    auto give_up = [&](const char* why) {
      bb_.gave_up = true;
      s.status = "gave_up";
      s.detail = why;
      frames_.back().outcome = "gave up";
      record(s, nullptr);
      return false;
    };
    if (fallback && give_up_within_m > 0)
      for (const auto& [step, at] : empty_door_grasps_)
        if (const double d = (at - pose_W.position).norm(); d < give_up_within_m) {
          char text[200];
          std::snprintf(text, sizeof text, "the fallback's target lies %.0f mm from step %d's, whose jaws closed on nothing "
                        "(cloth flat on the front): not grasped again", 1000 * d, step);
          return give_up(text);
        }
    if (tries_per_spot > 0 && give_up_within_m > 0) {
      std::vector<int> here;
      for (const auto& [step, at] : door_grasps_)
        if ((at - pose_W.position).norm() < give_up_within_m) here.push_back(step);
      if (static_cast<int>(here.size()) >= tries_per_spot) {
        std::string steps;
        for (const int k : here) steps += (steps.empty() ? "" : ", ") + std::to_string(k);
        char text[240];
        std::snprintf(text, sizeof text, "the target lies within %.0f mm of %zu door grasps of this episode (steps %s), "
                      "the most one spot gets (tries_per_spot %d): not grasped again", 1000 * give_up_within_m, here.size(),
                      steps.c_str(), tries_per_spot);
        return give_up(text);
      }
    }
    const auto o = crease::sim::judge_grasp(*machine_, pose_W, params);
    door_grasps_.emplace_back(s.index, pose_W.position);
    if (fallback && o.anchored_nodes == 0) empty_door_grasps_.emplace_back(s.index, pose_W.position);
    bb_.door_slipped = o.slipped;
    machine_ = crease::sim::machine_after_push(*machine_, o, "recover" + std::to_string(s.index));
    s.status = "grasped";
    s.simulated_s = o.simulated_s;
    s.outcome = o.success ? "pushed_in" : o.anchored_nodes == 0 ? "empty_grasp" : "not_pushed_in";
    s.detail = o.reason;
    record(s, &o);
    frames_.back().outcome = s.outcome;
    return o.success;
  }

  struct View {
    crease::Cloud cloud;
    int step = 0;
    std::string action, outcome;
    std::optional<Eigen::Vector3d> grasp;  // camera frame
  };
  static View view_of(const Perceived& p, int step, const std::string& action) {
    View v{p.cloud, step, action, "", std::nullopt};
    if (!p.spec.grasp_key.empty() && p.frame.has(p.spec.grasp_key)) v.grasp = p.frame.get<crease::GraspPose>(p.spec.grasp_key).position;
    return v;
  }

  // The run as a strip of frames: each perceived view (depth), the grasp, its step and outcome.
  void write_strip() const {
    if (frames_.empty()) return;
    std::vector<cv::Mat> tiles;
    for (const auto& f : frames_) {
      // Range scaled per view (2-98th percentile), so the bin and the closer door both show.
      std::vector<float> z(f.cloud.points.size(), std::numeric_limits<float>::quiet_NaN()), valid;
      for (std::size_t i = 0; i < z.size(); ++i)
        if (std::isfinite(f.cloud.points[i].z())) valid.push_back(z[i] = f.cloud.points[i].z());
      float lo = 0, hi = 1;
      if (valid.size() > 10) {
        std::sort(valid.begin(), valid.end());
        lo = valid[valid.size() * 2 / 100];
        hi = valid[valid.size() * 98 / 100];
      }
      cv::Mat img = crease::vis::field_image(f.cloud, z, lo, std::max(hi, lo + 0.01f), 1);
      if (const auto k = crease::estimate_pinhole(f.cloud); k && f.grasp) {
        const cv::Point at = crease::vis::to_pixel(*k, *f.grasp, 1);
        cv::circle(img, at, 5, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
      }
      cv::Mat tile;
      cv::resize(img, tile, cv::Size(224, 171));
      cv::rectangle(tile, {0, 0}, {223, 16}, cv::Scalar(255, 255, 255), cv::FILLED);
      const std::string label = std::to_string(f.step) + " " + f.action + (f.outcome.empty() ? "" : ": " + f.outcome);
      cv::putText(tile, label, {3, 12}, cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      tiles.push_back(tile);
    }
    const int per_row = 6, rows = static_cast<int>((tiles.size() + per_row - 1) / per_row);
    cv::Mat strip(rows * 171, std::min<int>(per_row, static_cast<int>(tiles.size())) * 224, CV_8UC3, cv::Scalar(255, 255, 255));
    for (std::size_t i = 0; i < tiles.size(); ++i)
      tiles[i].copyTo(strip(cv::Rect(static_cast<int>(i % per_row) * 224, static_cast<int>(i / per_row) * 171, 224, 171)));
    crease::vis::save_png(out_ + "/episode.png", strip);
  }

  const Task& task_;
  std::uint64_t seed_;
  std::string out_;
  bool quiet_;
  crease::picoflexx::Sensor sensor_;
  std::optional<crease::sim::Truth> bin_, machine_;
  std::shared_ptr<crease::Robot> robot_;               // the door pipeline's robot (null: none)
  Eigen::Isometry3d X_WB_ = Eigen::Isometry3d::Identity();  // its base in the machine's world
  std::vector<std::string> clothes_, dropped_;
  int loaded_ = 0, step_count_ = 0, loads_ = 0;
  std::map<std::string, int> views_;  // views rendered so far, per action (noise streams)
  std::vector<std::pair<int, Eigen::Vector3d>> empty_door_grasps_;  // fallback door grasps that closed on nothing: step, world
  std::vector<std::pair<int, Eigen::Vector3d>> door_grasps_;        // every door grasp: step, world
  std::vector<Eigen::Vector3d> slipped_picks_, slip_spots_;         // bin picks that slipped; where two of them did (world)
  Blackboard bb_;
  std::vector<Step> steps_;
  std::vector<View> frames_;
};

std::string fmt(double v, int decimals = 2) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

/// What a summary says it summarises (merged shards must agree on it).
struct Meta {
  std::string task, descriptor;
  std::map<std::string, std::string> pipelines;
  std::vector<std::string> clothes;
};
void write_summary(const Meta& meta, const json& all, const json& excluded, const std::string& output, bool quiet);
int merge(const std::vector<std::string>& args);
int compare(const std::vector<std::string>& args);

json read_json(const fs::path& p) {
  std::ifstream in(p);
  try {
    return json::parse(in);
  } catch (const std::exception& e) {
    throw crease::InputError("cannot read '" + p.string() + "': " + e.what());
  }
}

int run(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) throw UsageError("task needs a TASK.yaml");
  if (args[0] == "--help" || args[0] == "-h") {
    std::cout << kHelp;
    return kOk;
  }
  if (args[0] == "merge") return merge({args.begin() + 1, args.end()});
  if (args[0] == "compare") return compare({args.begin() + 1, args.end()});
  std::string file, output;
  std::optional<std::uint64_t> seed;
  int episodes = 1, jobs = 1, shard_index = 0, shard_count = 1;
  bool quiet = false, check_only = false;
  std::vector<std::string> clothes;
  std::map<std::string, std::string> overrides;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
      return args[++i];
    };
    auto number = [&](const std::string& v, long long lo, long long hi) {
      long long n = 0;
      if (!crease::yaml::parse_integer(v, n) || n < lo || n > hi)
        throw UsageError(a + " needs an integer from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got '" + v + "'");
      return n;
    };
    if (a == "--seed") seed = static_cast<std::uint64_t>(number(value(), 0, 1ll << 40));
    else if (a == "--episodes") episodes = static_cast<int>(number(value(), 1, 10000));
    else if (a == "--output") output = value();
    else if (a == "--quiet") quiet = true;
    else if (a == "--check") check_only = true;
    else if (a == "--jobs") jobs = static_cast<int>(number(value(), 1, 256));
    else if (a == "--shard") {
      const std::string v = value();
      const auto slash = v.find('/');
      long long i = 0, n = 0;
      if (slash == std::string::npos || !crease::yaml::parse_integer(v.substr(0, slash), i) ||
          !crease::yaml::parse_integer(v.substr(slash + 1), n) || n < 1 || i < 0 || i >= n)
        throw UsageError("--shard needs I/N with 0 <= I < N, got '" + v + "'");
      shard_index = static_cast<int>(i);
      shard_count = static_cast<int>(n);
    } else if (a == "--clothes") {
      std::stringstream ss(value());
      for (std::string c; std::getline(ss, c, ',');) {
        try {
          crease::sim::cloth_kind(c);
        } catch (const crease::Error& e) {
          throw UsageError(e.what());
        }
        clothes.push_back(c);
      }
    } else if (a == "--pipeline") {
      const std::string v = value();
      const auto eq = v.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == v.size())
        throw UsageError("--pipeline needs NAME=FILE (a pipeline the task declares: pick=FILE, recover=FILE, ...), got '" + v + "'");
      overrides[v.substr(0, eq)] = v.substr(eq + 1);
    } else if (a.rfind("--", 0) == 0) throw UsageError("unknown option '" + a + "'");
    else if (file.empty()) file = a;
    else throw UsageError("one TASK.yaml only (got '" + file + "' and '" + a + "')");
  }
  if (file.empty()) throw UsageError("task needs a TASK.yaml");
  if (!fs::exists(file)) throw crease::InputError("task descriptor '" + file + "' does not exist");
  const Task task = load_task(file, overrides);
  // Every pipeline is checked before the first episode.
  for (const auto& [k, f] : task.pipelines) crease::load_pipeline(f, crease::Registry::instance(), {std::string("/dev/null")});
  check_avoid_points(task.tree, task);
  if (!clothes.empty() && task.clothes.empty()) throw UsageError("--clothes: task '" + task.name + "' has no bin");
  if (!clothes.empty() && !task.bin_scene.empty()) throw UsageError("--clothes: task '" + task.name + "' starts at a saved bin (" + task.bin_scene + ")");
  if (clothes.empty()) clothes = task.clothes;
  if (check_only) {
    std::string names;
    for (const auto& [k, f] : task.pipelines) names += (names.empty() ? "" : ", ") + k + "=" + f;
    std::printf("%s: task '%s' is valid; its pipelines: %s\n", file.c_str(), task.name.c_str(), names.empty() ? "none" : names.c_str());
    return 0;
  }
  if (output.empty()) output = "out/" + task.name;
  const std::uint64_t first = seed.value_or(task.seed);
  fs::create_directories(output);
  // The episodes this process runs (a shard's share), dealt out to the jobs; each writes its
  // episode folder (episode.json, or excluded.json for a seed with no world), and the summary
  // is read back from the folders, so jobs and shards give the same figures as one run.
  std::vector<std::uint64_t> seeds;
  for (int e = shard_index; e < episodes; e += shard_count) seeds.push_back(first + static_cast<std::uint64_t>(e));
  const auto t0 = std::chrono::steady_clock::now();
  auto work = [&](int job) {
    const int mine = (static_cast<int>(seeds.size()) - job + jobs - 1) / jobs;
    int done = 0;
    for (std::size_t k = static_cast<std::size_t>(job); k < seeds.size(); k += static_cast<std::size_t>(jobs)) {
      const std::uint64_t s = seeds[k];
      const std::string dir = output + "/episode_" + std::to_string(s);
      fs::remove_all(dir);
      fs::create_directories(dir);
      if (!quiet) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("%sepisode %d/%d (seed %llu)%s\n", jobs > 1 ? ("[job " + std::to_string(job + 1) + "] ").c_str() : "", done + 1, mine,
                    static_cast<unsigned long long>(s), done == 0 ? "" : (", ETA " + fmt(el / done * (mine - done) / 60.0, 1) + " min").c_str());
        std::fflush(stdout);
      }
      // A seed whose world cannot be generated (a cloth that never settles in place) is excluded
      // and counted, as the benchmark suites do; it is not an episode that failed. Any other
      // error (a robot description not found, say) stops the run.
      std::unique_ptr<Episode> ep;
      try {
        ep = std::make_unique<Episode>(task, s, clothes, dir, quiet);
      } catch (const crease::SceneUnavailableError& err) {
        if (!quiet) std::printf("  [seed %llu] excluded: %s\n", static_cast<unsigned long long>(s), err.what());
        std::ofstream(dir + "/excluded.json") << json{{"seed", s}, {"reason", err.what()}}.dump(2) << "\n";
        ++done;
        continue;
      }
      ep->run();
      ++done;
    }
  };
  if (const int failed = crease::run_in_processes(std::min<int>(jobs, std::max<int>(1, static_cast<int>(seeds.size()))), work, "crease task"))
    throw crease::Error(std::to_string(failed) + " of " + std::to_string(jobs) + " jobs failed (their errors are above)");
  json all = json::array(), excluded = json::array();
  for (const std::uint64_t s : seeds) {
    const fs::path dir = fs::path(output) / ("episode_" + std::to_string(s));
    if (fs::exists(dir / "excluded.json")) excluded.push_back(read_json(dir / "excluded.json"));
    else all.push_back(read_json(dir / "episode.json"));
  }
  Meta meta{task.name, file, task.pipelines, clothes};
  write_summary(meta, all, excluded, output, quiet);
  return kOk;
}

/// `crease task merge --output DIR SHARD_DIR...`: one summary over the shards' episodes.
int merge(const std::vector<std::string>& args) {
  std::string output;
  std::vector<std::string> shards;
  bool quiet = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--output") {
      if (i + 1 >= args.size()) throw UsageError("--output needs a value");
      output = args[++i];
    } else if (args[i] == "--quiet") quiet = true;
    else if (args[i].rfind("--", 0) == 0) throw UsageError("merge: unknown option '" + args[i] + "'");
    else shards.push_back(args[i]);
  }
  if (output.empty() || shards.empty()) throw UsageError("merge needs --output DIR and at least one SHARD_DIR");
  std::optional<Meta> meta;
  std::map<std::uint64_t, json> results, excluded;
  for (const auto& d : shards) {
    const fs::path summary = fs::path(d) / "summary.json";
    if (!fs::exists(summary)) throw crease::InputError("shard '" + d + "' has no summary.json (did it finish?)");
    const json j = read_json(summary);
    Meta m{j.at("task").get<std::string>(), j.at("descriptor").get<std::string>(),
           j.at("pipelines").get<std::map<std::string, std::string>>(), j.at("clothes").get<std::vector<std::string>>()};
    if (meta && (m.task != meta->task || m.pipelines != meta->pipelines || m.clothes != meta->clothes))
      throw crease::InputError("shard '" + d + "' ran another task, pipelines or clothes than the first shard");
    meta = m;
    for (const auto& r : j.at("results")) {
      const auto s = r.at("seed").get<std::uint64_t>();
      if (results.count(s) || excluded.count(s)) throw crease::InputError("seed " + std::to_string(s) + " is in two shards");
      results[s] = r;
    }
    for (const auto& x : j.at("excluded_no_scene")) {
      const auto s = x.at("seed").get<std::uint64_t>();
      if (results.count(s) || excluded.count(s)) throw crease::InputError("seed " + std::to_string(s) + " is in two shards");
      excluded[s] = x;
    }
  }
  json all = json::array(), ex = json::array();
  for (const auto& [s, r] : results) all.push_back(r);
  for (const auto& [s, x] : excluded) ex.push_back(x);
  fs::create_directories(output);
  write_summary(*meta, all, ex, output, quiet);
  return kOk;
}

/// Where the bin picks pinch their sheets, over episodes: picks and loads within `kNearEdge_m` of
/// the flat sheet's edge against the rest. Why a summary line: in the recorded loop runs of seeds
/// 341-396 the picks within 6 cm of the edge slipped 30% of the time against 9%, and the loads
/// held there were left hanging out 35% of the time against 13% (docs/09, session 29), so a pick
/// variant that moves its targets off the edges shows it here before it shows in the grasp count.
struct SheetPlaces {
  static constexpr double kNearEdge_m = 0.06;
  static constexpr double kHanging = 0.01;  // a load leaving more than 1% of the cloth out
  int picks[2] = {0, 0}, slipped[2] = {0, 0}, loads[2] = {0, 0}, hanging[2] = {0, 0};  // [0] near the edge, [1] farther
  void add(const json& episode) {
    for (const auto& s : episode.value("steps", json::array())) {
      if (s.value("action", "") == "pick" && s.contains("judge")) {
        const json& e = s["judge"].value("pinch_from_edge_m", json(nullptr));
        if (!e.is_number()) continue;  // nothing pinched, or a run from before the judge reported it
        const int k = e.get<double>() < kNearEdge_m ? 0 : 1;
        ++picks[k];
        slipped[k] += s.value("outcome", "") == "slipped";
      }
      for (const auto& l : s.value("loads", json::array())) {
        if (!l.contains("hold_from_edge_m")) continue;
        const int k = l["hold_from_edge_m"].get<double>() < kNearEdge_m ? 0 : 1;
        ++loads[k];
        hanging[k] += l.value("hanging", 0.0) > kHanging;
      }
    }
  }
  json to_json() const {
    json j;
    const char* names[] = {"near_edge", "farther"};
    for (int k = 0; k < 2; ++k)
      j[names[k]] = {{"picks", picks[k]}, {"slipped", slipped[k]}, {"loads", loads[k]}, {"loads_hanging", hanging[k]}};
    j["near_edge_m"] = kNearEdge_m;
    j["hanging_fraction_over"] = kHanging;
    return j;
  }
  /// "12/40 (3 slipped)": the picks within kNearEdge_m of all picks that pinched; "-" for runs
  /// recorded before the judge reported it.
  std::string near_edge_cell() const {
    const int all = picks[0] + picks[1];
    if (all == 0) return "-";
    return std::to_string(picks[0]) + "/" + std::to_string(all) + " (" + std::to_string(slipped[0]) + " slipped)";
  }
  std::string markdown() const {
    auto share = [](int a, int n) { return n ? std::to_string(a) + "/" + std::to_string(n) + " (" + std::to_string(100 * a / n) + "%)" : std::string("-"); };
    std::ostringstream md;
    md << "\nWhere the bin picks pinch their sheets (the pinched node's distance from the flat sheet's edge):\n\n"
       << "| | picks | slipped | loads held there | left over 1% out after the load |\n|---|---|---|---|---|\n";
    const char* rows[] = {"within 6 cm of the edge", "6 cm or more"};
    for (int k = 0; k < 2; ++k)
      md << "| " << rows[k] << " | " << picks[k] << " | " << share(slipped[k], picks[k]) << " | " << loads[k] << " | " << share(hanging[k], loads[k]) << " |\n";
    return md.str();
  }
};

/// `crease task compare BASE VARIANT... [--output DIR]`: loop runs paired seed by seed. A loop
/// episode is deterministic given its seed and the actions taken (each action's views draw from
/// their own stream), so two runs on the same seeds differ only where their pipelines choose
/// differently; the paired sign test is then the honest test of "fewer grasps".
int compare(const std::vector<std::string>& args) {
  std::string output;
  std::vector<std::string> dirs;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--output") {
      if (i + 1 >= args.size()) throw UsageError("--output needs a value");
      output = args[++i];
    } else if (args[i].rfind("--", 0) == 0) throw UsageError("compare: unknown option '" + args[i] + "'");
    else dirs.push_back(args[i]);
  }
  if (dirs.size() < 2) throw UsageError("compare needs a BASE_DIR and at least one VARIANT_DIR");
  struct Run {
    std::string dir, task;
    std::vector<std::string> clothes;
    std::map<std::uint64_t, json> episodes;
  };
  std::vector<Run> runs;
  for (const auto& d : dirs) {
    const fs::path summary = fs::path(d) / "summary.json";
    if (!fs::exists(summary)) throw crease::InputError("'" + d + "' has no summary.json (a `crease task` --output or merge folder that finished)");
    const json j = read_json(summary);
    Run r{d, j.at("task").get<std::string>(), j.at("clothes").get<std::vector<std::string>>(), {}};
    for (const auto& e : j.at("results")) r.episodes[e.at("seed").get<std::uint64_t>()] = e;
    // The same seed with other clothes is another bin: nothing to pair.
    if (!runs.empty() && r.clothes != runs[0].clothes)
      throw crease::InputError("'" + d + "' ran other clothes than '" + runs[0].dir + "': its seeds are other bins");
    runs.push_back(std::move(r));
  }
  std::vector<std::uint64_t> seeds;
  for (const auto& [s, e] : runs[0].episodes) {
    bool everywhere = true;
    for (const auto& r : runs) everywhere = everywhere && r.episodes.count(s);
    if (everywhere) seeds.push_back(s);
  }
  if (seeds.empty()) throw crease::InputError("the runs share no seed: nothing to pair");
  std::set<std::uint64_t> unpaired;
  for (const auto& r : runs)
    for (const auto& [s, e] : r.episodes)
      if (!std::binary_search(seeds.begin(), seeds.end(), s)) unpaired.insert(s);
  auto failures_of = [](const json& e, const std::string& prefix) {
    int n = 0;
    for (const auto& [k, v] : e.at("failures").items())
      if (k.rfind(prefix, 0) == 0) n += v.get<int>();
    return n;
  };
  auto cell = [&](const json& e) {
    std::string c = e.at("complete").get<bool>() ? "yes" : "no";
    std::vector<std::string> why;
    if (int k = e.value("on_floor", 0)) why.push_back(std::to_string(k) + " on the floor");
    if (int k = e.at("hanging_out").get<int>()) why.push_back(std::to_string(k) + " hanging");
    if (int k = e.at("left_in_bin").get<int>()) why.push_back(std::to_string(k) + " in the bin");
    if (int k = static_cast<int>(e.at("dropped").size())) why.push_back(std::to_string(k) + " dropped");
    if (int k = e.value("nodes_in_machine_solid", 0)) why.push_back(std::to_string(k) + " cloth nodes inside the machine's solid parts");
    if (!why.empty()) {
      c += " (";
      for (std::size_t i = 0; i < why.size(); ++i) c += (i ? ", " : "") + why[i];
      c += ")";
    }
    c += ", " + std::to_string(e.at("grasps").get<int>()) + " (" + std::to_string(e.at("bin_grasps").get<int>()) + " + " +
         std::to_string(e.at("recovery_grasps").get<int>()) + ")";
    if (int k = failures_of(e, "pick: slipped")) c += ", " + std::to_string(k) + " slip" + (k > 1 ? "s" : "");
    // A door miss is a door grasp that failed; a step that gave up grasped nothing.
    if (int k = failures_of(e, "recover: ") - failures_of(e, "recover: gave_up")) c += ", " + std::to_string(k) + " door miss" + (k > 1 ? "es" : "");
    if (int k = failures_of(e, "recover: gave_up")) c += ", gave up " + std::to_string(k) + "x";
    return c;
  };
  std::ostringstream md;
  json out;
  out["seeds"] = seeds;
  md << "# " << runs[0].task << ": " << runs.size() << " runs paired on " << seeds.size() << " seed" << (seeds.size() > 1 ? "s" : "") << " ("
     << seeds.front() << "-" << seeds.back() << ")\n\n| seed |";
  for (std::size_t i = 0; i < runs.size(); ++i) md << " " << (i ? "" : "base: ") << runs[i].dir << " |";
  md << "\n|---|";
  for (std::size_t i = 0; i < runs.size(); ++i) md << "---|";
  md << "\n";
  for (const auto s : seeds) {
    md << "| " << s << " |";
    for (const auto& r : runs) md << " " << cell(r.episodes.at(s)) << " |";
    md << "\n";
  }
  md << "\n| run | complete | grasps per episode | bin + recovery | slips | door misses | on the floor | picks within 6 cm of a sheet's edge (slipped) | vs base: fewer / same / more (sign test p) |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  const double n = static_cast<double>(seeds.size());
  out["runs"] = json::array();
  for (std::size_t i = 0; i < runs.size(); ++i) {
    int complete = 0, slips = 0, misses = 0, floor = 0, fewer = 0, more = 0;
    double grasps = 0, bin = 0, rec = 0;
    SheetPlaces places;
    for (const auto s : seeds) {
      const json& e = runs[i].episodes.at(s);
      places.add(e);
      complete += e.at("complete").get<bool>();
      grasps += e.at("grasps").get<double>();
      bin += e.at("bin_grasps").get<double>();
      rec += e.at("recovery_grasps").get<double>();
      slips += failures_of(e, "pick: slipped");
      misses += failures_of(e, "recover: ") - failures_of(e, "recover: gave_up");
      floor += e.value("on_floor", 0);
      const int g = e.at("grasps").get<int>(), g0 = runs[0].episodes.at(s).at("grasps").get<int>();
      fewer += g < g0;
      more += g > g0;
    }
    const auto ci = crease::wilson_interval(complete, static_cast<int>(seeds.size()));
    const double p = crease::sign_test_p(fewer, more);
    md << "| " << runs[i].dir << " | " << complete << "/" << seeds.size() << " (" << fmt(ci.first) << "-" << fmt(ci.second) << ") | "
       << fmt(grasps / n) << " | " << fmt(bin / n) << " + " << fmt(rec / n) << " | " << slips << " | " << misses << " | " << floor << " | "
       << places.near_edge_cell() << " | "
       << (i == 0 ? std::string("(base)") : std::to_string(fewer) + " / " + std::to_string(static_cast<int>(n) - fewer - more) + " / " +
                                               std::to_string(more) + " (p = " + fmt(p) + ")")
       << " |\n";
    json rj = {{"dir", runs[i].dir},          {"task", runs[i].task}, {"complete", complete},   {"complete_wilson95", {ci.first, ci.second}},
               {"mean_grasps", grasps / n},   {"mean_bin_grasps", bin / n}, {"mean_recovery_grasps", rec / n}, {"slips", slips},
               {"door_misses", misses},       {"on_floor", floor}};
    rj["sheet_places"] = places.to_json();
    if (i > 0) rj.update({{"fewer_grasps", fewer}, {"more_grasps", more}, {"sign_test_p", p}});
    out["runs"].push_back(rj);
  }
  if (!unpaired.empty()) {
    md << "\nLeft out (not in every run): seeds";
    for (const auto s : unpaired) md << " " << s;
    md << ".\n";
    out["unpaired_seeds"] = unpaired;
  }
  md << "\nThe paper: 5.2 grasps to load 4 clothes. Paired on the same seeds; the sign test counts the seeds with fewer and\n"
        "with more grasps than the base (ties dropped).\n";
  std::cout << md.str();
  if (!output.empty()) {
    fs::create_directories(output);
    std::ofstream(output + "/compare.md") << md.str();
    std::ofstream(output + "/compare.json") << out.dump(2) << "\n";
    // Grasps per seed, one line per run, the paper's 5.2 dashed: where the runs part is visible.
    int most = 6;
    for (const auto& r : runs)
      for (const auto s : seeds) most = std::max(most, r.episodes.at(s).at("grasps").get<int>());
    const int left = 40, top = 36, w = std::max(360, 36 * static_cast<int>(seeds.size())), h = 240;
    cv::Mat img(top + h + 56 + 18 * static_cast<int>(runs.size()), left + w + 20, CV_8UC3, cv::Scalar(255, 255, 255));
    const cv::Scalar colours[] = {{60, 60, 60}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214}, {189, 103, 148}, {180, 119, 31}};
    auto x_of = [&](std::size_t k) { return left + static_cast<int>((k + 0.5) * w / seeds.size()); };
    auto y_of = [&](double g) { return top + h - static_cast<int>(std::lround(g * h / (most + 1))); };
    cv::putText(img, runs[0].task + ": grasps per episode, seed by seed", {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
    for (int g = 0; g <= most + 1; g += 2) {
      cv::line(img, {left, y_of(g)}, {left + w, y_of(g)}, {225, 225, 225}, 1);
      cv::putText(img, std::to_string(g), {10, y_of(g) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.35, {0, 0, 0}, 1, cv::LINE_AA);
    }
    for (int x = left; x < left + w; x += 12) cv::line(img, {x, y_of(5.2)}, {std::min(x + 6, left + w), y_of(5.2)}, {0, 0, 220}, 1);
    for (std::size_t k = 0; k < seeds.size(); ++k)
      cv::putText(img, std::to_string(seeds[k]), {x_of(k) - 12, top + h + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.33, {0, 0, 0}, 1, cv::LINE_AA);
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const cv::Scalar col = colours[i % 6];
      const int dx = static_cast<int>(i) * 3 - static_cast<int>(runs.size());  // ties side by side
      for (std::size_t k = 0; k < seeds.size(); ++k) {
        const json& e = runs[i].episodes.at(seeds[k]);
        const cv::Point at(x_of(k) + dx, y_of(e.at("grasps").get<double>()));
        if (k > 0) cv::line(img, {x_of(k - 1) + dx, y_of(runs[i].episodes.at(seeds[k - 1]).at("grasps").get<double>())}, at, col, 1, cv::LINE_AA);
        if (e.at("complete").get<bool>()) cv::circle(img, at, 4, col, cv::FILLED, cv::LINE_AA);
        else cv::circle(img, at, 4, col, 1, cv::LINE_AA);  // open: the episode left a cloth out
      }
      const int ly = top + h + 34 + 18 * static_cast<int>(i);
      cv::circle(img, {16, ly - 4}, 4, col, cv::FILLED, cv::LINE_AA);
      cv::putText(img, (i ? "" : "base: ") + runs[i].dir, {28, ly}, cv::FONT_HERSHEY_SIMPLEX, 0.38, {0, 0, 0}, 1, cv::LINE_AA);
    }
    cv::putText(img, "dashed: the paper's 5.2; open circle: the episode left a cloth out", {8, img.rows - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.35,
                {0, 0, 220}, 1, cv::LINE_AA);
    crease::vis::save_png(output + "/compare.png", img);
    std::cout << "\nwrote " << output << "/compare.md, compare.json, compare.png\n";
  }
  return kOk;
}

/// The summary over episodes (each an episode.json), as summary.json and summary.md.
void write_summary(const Meta& meta, const json& all, const json& excluded, const std::string& output, bool quiet) {
  std::uint64_t first = ~0ull, last = 0;
  for (const auto* list : {&all, &excluded})
    for (const auto& e : *list) {
      first = std::min(first, e.at("seed").get<std::uint64_t>());
      last = std::max(last, e.at("seed").get<std::uint64_t>());
    }
  if (first == ~0ull) first = last = 0;
  json sum;
  sum["task"] = meta.task;
  sum["descriptor"] = meta.descriptor;
  sum["pipelines"] = meta.pipelines;
  sum["episodes"] = static_cast<int>(all.size());
  sum["excluded_no_scene"] = excluded;
  sum["first_seed"] = first;
  sum["clothes"] = meta.clothes;
  int complete = 0;
  std::vector<double> bin_grasps, attempts, grasps, per_cloth, recoveries, sim_s, load_depths;
  std::map<std::string, int> failures;
  int single = 0, multi = 0, left = 0, hanging = 0, on_floor = 0, dropped = 0, leaked_episodes = 0;
  SheetPlaces places;
  for (const auto& e : all) {
    leaked_episodes += e.value("nodes_in_machine_solid", 0) > 0;
    complete += e["complete"].get<bool>();
    bin_grasps.push_back(e["bin_grasps"]);
    attempts.push_back(e["bin_attempts"]);
    grasps.push_back(e["grasps"]);
    per_cloth.push_back(e["grasps_per_cloth"]);
    recoveries.push_back(e["recovery_grasps"]);
    sim_s.push_back(e["simulated_s"]);
    single += e["single_picks"].get<int>();
    multi += e["multi_picks"].get<int>();
    left += e["left_in_bin"].get<int>();
    hanging += e["hanging_out"].get<int>();
    on_floor += e.value("on_floor", 0);
    dropped += static_cast<int>(e["dropped"].size());
    for (const auto& [k, v] : e["failures"].items()) failures[k] += v.get<int>();
    for (const auto& d : e.value("load_depths_reached_m", json::array())) load_depths.push_back(d.get<double>());
    places.add(e);
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
  };
  const int ran = static_cast<int>(all.size());
  const auto ci = crease::wilson_interval(complete, ran);
  sum["complete"] = complete;
  sum["complete_wilson95"] = {ci.first, ci.second};
  sum["mean_bin_grasps"] = mean(bin_grasps);
  sum["mean_bin_attempts"] = mean(attempts);
  sum["mean_recovery_grasps"] = mean(recoveries);
  sum["mean_grasps"] = mean(grasps);
  sum["mean_grasps_per_cloth"] = mean(per_cloth);
  sum["single_picks"] = single;
  sum["multi_picks"] = multi;
  sum["failures"] = failures;
  sum["clothes_left_in_bin"] = left;
  sum["clothes_hanging_out"] = hanging;
  sum["clothes_on_floor"] = on_floor;
  sum["clothes_dropped"] = dropped;
  sum["episodes_with_cloth_in_machine_solid"] = leaked_episodes;
  sum["mean_simulated_s"] = mean(sim_s);
  sum["planned_loads"] = static_cast<int>(load_depths.size());
  sum["mean_load_depth_reached_m"] = mean(load_depths);
  sum["sheet_places"] = places.to_json();
  sum["results"] = all;
  std::ofstream(output + "/summary.json") << sum.dump(2) << "\n";
  std::ostringstream md;
  md << "# " << meta.task << ": " << ran << " episode" << (ran == 1 ? "" : "s") << " (seeds " << first << "-"
     << last << (excluded.empty() ? "" : ", " + std::to_string(excluded.size()) + " excluded: no scene")
     << ")\n\n"
     << "| seed | bin grasps | attempts | single | multi | recoveries | grasps per cloth | left in bin | hanging out | on the floor | complete | simulated s |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& e : all)
    md << "| " << e["seed"].get<std::uint64_t>() << " | " << e["bin_grasps"].get<int>() << " | " << e["bin_attempts"].get<int>() << " | "
       << e["single_picks"].get<int>() << " | " << e["multi_picks"].get<int>() << " | " << e["recovery_grasps"].get<int>() << " | "
       << fmt(e["grasps_per_cloth"].get<double>()) << " | " << e["left_in_bin"].get<int>() << " | " << e["hanging_out"].get<int>() << " | "
       << e.value("on_floor", 0) << " | " << (e["complete"].get<bool>() ? "yes" : "no") << " | " << fmt(e["simulated_s"].get<double>(), 1) << " |\n";
  md << "\nComplete (bin empty, nothing hanging out, nothing on the floor or dropped, no cloth inside the machine's solid parts): " << complete << "/" << ran << " (Wilson 95% "
     << fmt(ci.first) << "-" << fmt(ci.second) << "). Mean bin grasps " << fmt(mean(bin_grasps)) << " (attempts " << fmt(mean(attempts))
     << "), recovery grasps " << fmt(mean(recoveries)) << ", all grasps " << fmt(mean(grasps)) << " (" << fmt(mean(per_cloth))
     << " per cloth). The paper: 5.2 grasps to empty a bin of 4 clothes; 1.8 (small towel) and 3.2 (big towel) to insert a hanging cloth.\n";
  if (!load_depths.empty())
    md << "\nLoads: " << load_depths.size() << " planned on the arm, the tips " << fmt(100 * mean(load_depths), 1) << " cm past the front on average ("
       << fmt(100 * *std::min_element(load_depths.begin(), load_depths.end()), 1) << "-" << fmt(100 * *std::max_element(load_depths.begin(), load_depths.end()), 1)
       << " cm).\n";
  if (places.picks[0] + places.picks[1] + places.loads[0] + places.loads[1] > 0) md << places.markdown();
  if (leaked_episodes)
    md << "\nSimulation check: " << leaked_episodes << " episode(s) end with cloth inside the machine's solid parts (a leak of the simulated machine, not a load).\n";
  if (!failures.empty()) {
    md << "\nFailures by kind:";
    for (const auto& [k, v] : failures) md << " " << k << " " << v << ";";
    md << "\n";
  }
  std::ofstream(output + "/summary.md") << md.str();
  if (!quiet) std::cout << "\n" << md.str() << "\nwrote " << output << "/summary.json, summary.md, episode_*/\n";
}
}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "crease task: " << e.what() << "\n(see crease task --help)\n";
    return kUsage;
  } catch (const crease::ConfigError& e) {
    std::cerr << "crease task: " << e.what() << "\n";
    return kUsage;
  } catch (const std::exception& e) {
    std::cerr << "crease task: " << e.what() << "\n";
    return kRuntime;
  }
}
