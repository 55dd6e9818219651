#include "suite.hpp"

#include <crease/error.hpp>
#include <crease/pipeline.hpp>
#include <crease/processes.hpp>
#include <crease/stats.hpp>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

namespace crease {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Variant {
  std::string name, pipeline;  // pipeline: absolute path
};
struct Task {
  std::string name;
  double paper_success = -1;  // < 0: the paper gives none
  std::vector<std::string> clothes;
  std::vector<std::string> suite_clothes;  // as the suite file lists them: seeds follow this order
  int trials = 10;
  std::uint64_t first_seed = 1;
  std::map<std::string, std::string> source;  // extra source parameters
  std::vector<Variant> variants;
};
struct Suite {
  std::string name, description, paper, judge = "judge", file;
  std::vector<Task> tasks;
};

ConfigError config_error(const std::string& file, int line, int column, const std::string& key, const std::string& what) {
  Diagnostic d;
  d.file = file;
  d.line = line;
  d.column = column;
  d.key = key;
  d.message = what;
  return ConfigError({d});
}

[[noreturn]] void bad(const std::string& file, const YAML::Node& n, const std::string& key, const std::string& what) {
  throw config_error(file, n.Mark().line + 1, n.Mark().column + 1, key, what);
}

void check_keys(const std::string& file, const YAML::Node& n, const std::string& where, const std::set<std::string>& required,
                const std::set<std::string>& optional) {
  if (!n.IsMap()) bad(file, n, where, "must be a map");
  for (const auto& kv : n) {
    const std::string k = kv.first.Scalar();
    if (!required.count(k) && !optional.count(k)) {
      std::string known;
      for (const auto& r : required) known += (known.empty() ? "" : ", ") + r;
      for (const auto& o : optional) known += (known.empty() ? "" : ", ") + o;
      bad(file, kv.first, k, "unknown key in " + where + " (known: " + known + ")");
    }
  }
  for (const auto& r : required)
    if (!n[r]) bad(file, n, r, "missing in " + where);
}

template <class T>
T scalar(const std::string& file, const YAML::Node& n, const std::string& key) {
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    bad(file, n, key, "wrong type");
  }
}

fs::path find_suite(const std::string& name) {
  if (fs::exists(name) && fs::is_regular_file(name)) return name;
  std::vector<fs::path> places = {fs::path("pipelines/bench/suites") / (name + ".yaml")};
  std::error_code ec;
  const auto exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    places.push_back(exe.parent_path() / "../../pipelines/bench/suites" / (name + ".yaml"));  // build tree
    places.push_back(exe.parent_path() / "../share/crease/pipelines/bench/suites" / (name + ".yaml"));
  }
  for (const auto& p : places)
    if (fs::exists(p)) return fs::canonical(p);
  std::string known;
  for (const auto& dir : {fs::path("pipelines/bench/suites"), ec ? fs::path() : exe.parent_path() / "../../pipelines/bench/suites"})
    if (!dir.empty() && fs::is_directory(dir))
      for (const auto& e : fs::directory_iterator(dir))
        if (e.path().extension() == ".yaml") known += (known.empty() ? "" : ", ") + e.path().stem().string();
  throw Error("no suite '" + name + "' (looked for pipelines/bench/suites/" + name + ".yaml here and beside the executable); known: " +
              (known.empty() ? "none found" : known));
}

Suite load_suite(const std::string& name) {
  const fs::path path = find_suite(name);
  const std::string file = path.string();
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::ParserException& e) {
    throw config_error(file, e.mark.line + 1, e.mark.column + 1, "", e.msg);
  } catch (const YAML::Exception& e) {
    throw config_error(file, 0, 0, "", e.what());
  }
  check_keys(file, root, "the suite", {"crease_suite", "name", "tasks"}, {"description", "paper", "judge"});
  if (scalar<int>(file, root["crease_suite"], "crease_suite") != 1) bad(file, root["crease_suite"], "crease_suite", "only version 1 is known");
  Suite s;
  s.file = file;
  s.name = scalar<std::string>(file, root["name"], "name");
  if (root["description"]) s.description = scalar<std::string>(file, root["description"], "description");
  if (root["paper"]) s.paper = scalar<std::string>(file, root["paper"], "paper");
  if (root["judge"]) s.judge = scalar<std::string>(file, root["judge"], "judge");
  if (!root["tasks"].IsSequence() || root["tasks"].size() == 0) bad(file, root["tasks"], "tasks", "must be a non-empty list");
  for (const auto& tn : root["tasks"]) {
    check_keys(file, tn, "a task", {"name", "clothes", "trials", "first_seed", "variants"}, {"paper_success", "source"});
    Task t;
    t.name = scalar<std::string>(file, tn["name"], "name");
    if (tn["paper_success"]) t.paper_success = scalar<double>(file, tn["paper_success"], "paper_success");
    if (!tn["clothes"].IsSequence() || tn["clothes"].size() == 0) bad(file, tn["clothes"], "clothes", "must be a non-empty list");
    for (const auto& c : tn["clothes"]) t.clothes.push_back(scalar<std::string>(file, c, "clothes"));
    t.suite_clothes = t.clothes;
    t.trials = scalar<int>(file, tn["trials"], "trials");
    if (t.trials < 1) bad(file, tn["trials"], "trials", "must be at least 1");
    t.first_seed = scalar<std::uint64_t>(file, tn["first_seed"], "first_seed");
    if (tn["source"]) {
      if (!tn["source"].IsMap()) bad(file, tn["source"], "source", "must be a map of source parameters");
      for (const auto& kv : tn["source"]) t.source[kv.first.Scalar()] = scalar<std::string>(file, kv.second, kv.first.Scalar());
    }
    if (!tn["variants"].IsSequence() || tn["variants"].size() == 0) bad(file, tn["variants"], "variants", "must be a non-empty list");
    std::set<std::string> names;
    for (const auto& vn : tn["variants"]) {
      check_keys(file, vn, "a variant", {"name", "pipeline"}, {});
      Variant v{scalar<std::string>(file, vn["name"], "name"), scalar<std::string>(file, vn["pipeline"], "pipeline")};
      if (!names.insert(v.name).second) bad(file, vn["name"], "name", "variant '" + v.name + "' appears twice");
      const fs::path p = path.parent_path() / v.pipeline;
      if (!fs::exists(p)) bad(file, vn["pipeline"], "pipeline", "no such descriptor: " + p.string());
      v.pipeline = fs::canonical(p).string();
      t.variants.push_back(v);
    }
    s.tasks.push_back(std::move(t));
  }
  return s;
}

// One scene = one (task, cloth, trial): every variant runs on it, in the same process (the
// scene is generated once and cached there).
struct SceneTrial {
  std::size_t task;
  std::string cloth;
  std::uint64_t seed;
  int index;  // global, for sharding
};
std::vector<SceneTrial> enumerate(const Suite& s, int trials_override) {
  std::vector<SceneTrial> all;
  for (std::size_t t = 0; t < s.tasks.size(); ++t) {
    const Task& task = s.tasks[t];
    const int n = trials_override > 0 ? trials_override : task.trials;
    for (const auto& cloth : task.clothes) {
      const auto c = static_cast<std::uint64_t>(std::find(task.suite_clothes.begin(), task.suite_clothes.end(), cloth) - task.suite_clothes.begin());
      for (int k = 0; k < n; ++k) all.push_back({t, cloth, task.first_seed + 100 * c + static_cast<std::uint64_t>(k), static_cast<int>(all.size())});
    }
  }
  return all;
}

std::string record_name(const Task& t, const Variant& v, const SceneTrial& st) {
  return t.name + "__" + v.name + "__" + st.cloth + "__" + std::to_string(st.seed) + ".json";
}

// Failure kinds: the judge's reason up to its details (numbers), or the frame's status when
// no grasp came out.
std::string failure_kind(const std::string& reason) {
  if (reason.rfind("finger collision with bin_wall", 0) == 0) return "finger collision with a bin wall";
  if (reason.rfind("finger collision with", 0) == 0) return "finger collision with the machine";
  std::string k = reason.substr(0, std::min(reason.find(':'), reason.find(" (")));
  while (!k.empty() && (k.back() == ' ' || k.back() == ',')) k.pop_back();
  return k;
}

json run_trial(const Suite& s, const Task& t, const Variant& v, const SceneTrial& st) {
  LoadOptions lo;
  lo.source_params = t.source;
  lo.source_params["cloth"] = st.cloth;
  lo.source_params["seed"] = std::to_string(st.seed);
  json r = {{"suite", s.name}, {"task", t.name}, {"variant", v.name}, {"cloth", st.cloth}, {"seed", st.seed}, {"trial", st.index}};
  Frame f;
  std::optional<Pipeline> p;
  try {
    p.emplace(load_pipeline(v.pipeline, Registry::instance(), lo));
    if (!p->next(f)) throw Error("the source gave no frame");
  } catch (const SceneUnavailableError& e) {
    // No scene (a simulated drop that never settled): not a grasp, so not counted for or
    // against any variant; counted apart. Any other error (a descriptor, a plugin, a robot
    // description) stops the suite.
    r["excluded"] = std::string("no scene: ") + e.what();
    r["success"] = 0;
    return r;
  }
  try {
    p->process(f, "");
  } catch (const ConfigError&) {
    throw;  // a broken descriptor is the user's to fix, not a failed trial
  } catch (const std::exception& e) {
    r["status"] = "error";
    r["success"] = 0;
    r["failure"] = "error: " + failure_kind(e.what());
    r["reason"] = e.what();
    return r;
  }
  r["status"] = f.status;
  if (f.looks > 0) r["looks"] = f.looks;  // views taken again (look_again)
  json ms = json::object();
  for (const auto& tm : f.timings) ms[tm.stage_id] = ms.value(tm.stage_id, 0.0) + tm.ms;  // a stage run on two views: both runs
  r["stage_ms"] = ms;
  const std::string key = s.judge + ".outcome";
  if (f.has(key) && f.type_of(key) == PortType::report) {
    const Report& rep = f.get<Report>(key);
    json o = json::object();
    for (const auto& [k, x] : rep.numbers) o[k] = x;
    for (const auto& [k, x] : rep.texts) o[k] = x;
    const double* ok = rep.number("success");
    if (!ok) throw Error("stage '" + s.judge + "' of " + v.pipeline + " reports no `success`");
    r["success"] = *ok > 0.5 ? 1 : 0;
    r["outcome"] = o;
    r["reason"] = o.value("reason", "");
    if (!r["success"].get<int>()) r["failure"] = failure_kind(r["reason"].get<std::string>());
  } else {
    r["success"] = 0;
    r["failure"] = "no grasp: " + f.status;
    r["reason"] = f.reason;
  }
  return r;
}

std::string fixed(double x, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << x;
  return s.str();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

json counts(int k, int n) {
  const auto [lo, hi] = wilson_interval(k, n);
  return {{"successes", k}, {"trials", n}, {"rate", n ? static_cast<double>(k) / n : 0.0}, {"wilson95", {lo, hi}}};
}

// Summary of a suite's records: per task and variant, success with Wilson 95% intervals, per
// cloth kind, failures by kind; overall per variant; stage medians (timing, kept apart: the
// figures are deterministic, the times are not).
json summarise(const Suite& s, const std::vector<json>& records, int trials_override) {
  json sum;
  sum["suite"] = s.name;
  sum["trials_per_cloth"] = json::object();
  json results = json::array(), timing = json::object();
  std::map<std::string, std::pair<int, int>> overall;
  std::vector<std::string> variant_order;
  for (const auto& t : s.tasks) {
    sum["trials_per_cloth"][t.name] = trials_override > 0 ? trials_override : t.trials;
    for (const auto& v : t.variants) {
      if (std::find(variant_order.begin(), variant_order.end(), v.name) == variant_order.end()) variant_order.push_back(v.name);
      int k = 0, n = 0;
      std::map<std::string, std::pair<int, int>> by_cloth;
      std::map<std::string, int> failures;
      std::map<std::string, std::vector<double>> ms;
      int excluded = 0;
      for (const auto& r : records) {
        if (r["task"] != t.name || r["variant"] != v.name) continue;
        if (r.contains("excluded")) {
          ++excluded;
          continue;
        }
        ++n;
        const int ok = r["success"].get<int>();
        k += ok;
        auto& bc = by_cloth[r["cloth"].get<std::string>()];
        bc.first += ok;
        ++bc.second;
        if (!ok) ++failures[r.value("failure", "?")];
        if (r.contains("stage_ms"))
          for (const auto& [stage, x] : r["stage_ms"].items()) ms[stage].push_back(x.get<double>());
      }
      json e = {{"task", t.name}, {"variant", v.name}};
      e.update(counts(k, n));
      if (t.paper_success >= 0) e["paper"] = t.paper_success;
      for (const auto& c : t.clothes) e["by_cloth"][c] = counts(by_cloth[c].first, by_cloth[c].second);
      e["failures"] = failures;
      e["excluded_no_scene"] = excluded;
      results.push_back(e);
      for (const auto& [stage, x] : ms) timing[t.name][v.name][stage] = median(x);
      overall[v.name].first += k;
      overall[v.name].second += n;
    }
  }
  sum["results"] = results;
  // Paired by scene (cloth, seed) against the task's first variant: which scenes one of the two
  // grasped and the other did not, with the sign test over those. On the same scenes this ranks
  // variants that overlapping Wilson intervals cannot.
  json paired = json::array();
  for (const auto& t : s.tasks) {
    if (t.variants.size() < 2) continue;
    auto outcomes = [&](const std::string& variant) {
      std::map<std::pair<std::string, int>, int> m;
      for (const auto& r : records)
        if (r["task"] == t.name && r["variant"] == variant && !r.contains("excluded"))
          m[{r["cloth"].get<std::string>(), r["seed"].get<int>()}] = r["success"].get<int>();
      return m;
    };
    const auto ref = outcomes(t.variants.front().name);
    for (std::size_t vi = 1; vi < t.variants.size(); ++vi) {
      int scenes = 0, ref_better = 0, variant_better = 0;
      for (const auto& [scene, ok] : outcomes(t.variants[vi].name)) {
        const auto it = ref.find(scene);
        if (it == ref.end()) continue;
        ++scenes;
        ref_better += it->second && !ok;
        variant_better += ok && !it->second;
      }
      paired.push_back({{"task", t.name},
                        {"reference", t.variants.front().name},
                        {"variant", t.variants[vi].name},
                        {"scenes", scenes},
                        {"reference_better", ref_better},
                        {"variant_better", variant_better},
                        {"same", scenes - ref_better - variant_better},
                        {"sign_test_p", sign_test_p(ref_better, variant_better)}});
    }
  }
  sum["paired"] = paired;
  json ov = json::array();
  for (const auto& v : variant_order) {
    json e = {{"variant", v}};
    e.update(counts(overall[v].first, overall[v].second));
    ov.push_back(e);
  }
  sum["overall"] = ov;
  sum["median_stage_ms"] = timing;
  sum["records"] = records.size();
  return sum;
}

std::string markdown(const Suite& s, const json& sum) {
  std::ostringstream md;
  md << "## Suite `" << s.name << "`\n\n";
  if (!s.description.empty()) md << s.description << "\n\n";
  if (!s.paper.empty()) md << "Paper: " << s.paper << "\n\n";
  md << "| task | variant | success | rate | Wilson 95% | paper | by cloth | failures | no scene |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& e : sum["results"]) {
    std::string cloth, fails;
    for (const auto& [c, x] : e["by_cloth"].items())
      cloth += (cloth.empty() ? "" : ", ") + c + " " + std::to_string(x["successes"].get<int>()) + "/" + std::to_string(x["trials"].get<int>());
    std::vector<std::pair<int, std::string>> f;
    for (const auto& [why, n] : e["failures"].items()) f.push_back({-n.get<int>(), why});
    std::sort(f.begin(), f.end());
    for (const auto& [n, why] : f) fails += (fails.empty() ? "" : "; ") + why + " x" + std::to_string(-n);
    md << "| " << e["task"].get<std::string>() << " | " << e["variant"].get<std::string>() << " | " << e["successes"].get<int>() << "/"
       << e["trials"].get<int>() << " | " << fixed(e["rate"].get<double>(), 2) << " | " << fixed(e["wilson95"][0].get<double>(), 2) << "-"
       << fixed(e["wilson95"][1].get<double>(), 2) << " | " << (e.contains("paper") ? fixed(e["paper"].get<double>(), 2) : "-") << " | "
       << cloth << " | " << (fails.empty() ? "-" : fails) << " | " << e["excluded_no_scene"].get<int>() << " |\n";
  }
  std::string task_of_table;
  for (const auto& e : sum["paired"]) {
    if (e["task"] != task_of_table) {
      task_of_table = e["task"].get<std::string>();
      md << "\nPaired by scene, " << task_of_table << ", against `" << e["reference"].get<std::string>()
         << "` (two-sided sign test over the scenes where the two differ):\n\n"
         << "| task | variant | scenes | " << e["reference"].get<std::string>() << " better | variant better | same | sign test p |\n"
         << "|---|---|---|---|---|---|---|\n";
    }
    md << "| " << task_of_table << " | " << e["variant"].get<std::string>() << " | " << e["scenes"].get<int>() << " | "
       << e["reference_better"].get<int>() << " | " << e["variant_better"].get<int>() << " | " << e["same"].get<int>() << " | "
       << fixed(e["sign_test_p"].get<double>(), 3) << " |\n";
  }
  if (s.tasks.size() > 1) {
    md << "\n| all tasks | success | Wilson 95% |\n|---|---|---|\n";
    for (const auto& e : sum["overall"])
      md << "| " << e["variant"].get<std::string>() << " | " << e["successes"].get<int>() << "/" << e["trials"].get<int>() << " | "
         << fixed(e["wilson95"][0].get<double>(), 2) << "-" << fixed(e["wilson95"][1].get<double>(), 2) << " |\n";
  }
  return md.str();
}

const cv::Scalar kColours[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214}, {189, 103, 148}, {75, 86, 140}, {194, 119, 227}};

// Success rate per cloth kind and task, one bar per variant, Wilson 95% whiskers.
void success_png(const Suite& s, const json& sum, const fs::path& file) {
  std::vector<std::pair<std::string, std::string>> groups;  // task, cloth (plus "all")
  std::vector<std::string> variants;
  for (const auto& t : s.tasks) {
    for (const auto& c : t.clothes) groups.push_back({t.name, c});
    groups.push_back({t.name, "all"});
    for (const auto& v : t.variants)
      if (std::find(variants.begin(), variants.end(), v.name) == variants.end()) variants.push_back(v.name);
  }
  const int bar = 12, gap = 14, plot_h = 260, top = 40, left = 50;
  const int group_w = bar * static_cast<int>(variants.size()) + gap;
  cv::Mat img(top + plot_h + 140 + 18 * static_cast<int>(variants.size()), std::max(500, left + group_w * static_cast<int>(groups.size()) + 20),
              CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(img, "suite " + s.name + ": success per cloth kind (Wilson 95%)", {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  for (int q = 0; q <= 4; ++q) {
    const int y = top + plot_h - q * plot_h / 4;
    cv::line(img, {left, y}, {img.cols - 10, y}, {220, 220, 220}, 1);
    cv::putText(img, fixed(q * 0.25, 2), {8, y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.35, {0, 0, 0}, 1, cv::LINE_AA);
  }
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const int x0 = left + static_cast<int>(g) * group_w;
    for (std::size_t vi = 0; vi < variants.size(); ++vi) {
      for (const auto& e : sum["results"]) {
        if (e["task"] != groups[g].first || e["variant"] != variants[vi]) continue;
        const json& c = groups[g].second == "all" ? e : e["by_cloth"][groups[g].second];
        if (c["trials"].get<int>() == 0) continue;
        const int x = x0 + static_cast<int>(vi) * bar;
        auto ypix = [&](double r) { return top + plot_h - static_cast<int>(std::lround(r * plot_h)); };
        cv::rectangle(img, {x, ypix(c["rate"].get<double>())}, {x + bar - 2, top + plot_h}, kColours[vi % 7], cv::FILLED);
        const int xm = x + bar / 2 - 1;
        cv::line(img, {xm, ypix(c["wilson95"][0].get<double>())}, {xm, ypix(c["wilson95"][1].get<double>())}, {0, 0, 0}, 1);
      }
    }
    const std::string text = groups[g].first + " " + groups[g].second;
    cv::putText(img, text.substr(0, 18), {x0, top + plot_h + 14 + 12 * static_cast<int>(g % 3)}, cv::FONT_HERSHEY_SIMPLEX, 0.32, {0, 0, 0}, 1,
                cv::LINE_AA);
  }
  // The paper's figure per task: a red line over that task's groups.
  for (const auto& t : s.tasks) {
    if (t.paper_success < 0) continue;
    int first = -1, last = -1;
    for (std::size_t g = 0; g < groups.size(); ++g)
      if (groups[g].first == t.name) last = static_cast<int>(g), first = first < 0 ? static_cast<int>(g) : first;
    const int y = top + plot_h - static_cast<int>(std::lround(t.paper_success * plot_h));
    cv::line(img, {left + first * group_w, y}, {left + (last + 1) * group_w - gap, y}, {0, 0, 220}, 2);
  }
  const int ly = top + plot_h + 60;
  for (std::size_t vi = 0; vi < variants.size(); ++vi) {
    cv::rectangle(img, {10, ly + 18 * static_cast<int>(vi)}, {22, ly + 12 + 18 * static_cast<int>(vi)}, kColours[vi % 7], cv::FILLED);
    cv::putText(img, variants[vi], {28, ly + 11 + 18 * static_cast<int>(vi)}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  }
  const int py = ly + 18 * static_cast<int>(variants.size());
  cv::line(img, {10, py + 6}, {22, py + 6}, {0, 0, 220}, 2);
  cv::putText(img, "the paper's real figure", {28, py + 11}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  cv::imwrite(file.string(), img);
}

// Median time per stage per variant (first task's), one bar per variant.
void stages_png(const json& sum, const fs::path& file) {
  std::vector<std::string> stages, variants;
  double vmax = 1e-6;
  for (const auto& [task, per_variant] : sum["median_stage_ms"].items())
    for (const auto& [v, st] : per_variant.items()) {
      const std::string name = task + ":" + v;
      variants.push_back(name);
      for (const auto& [stage, ms] : st.items()) {
        if (std::find(stages.begin(), stages.end(), stage) == stages.end()) stages.push_back(stage);
        vmax = std::max(vmax, ms.get<double>());
      }
    }
  const int row = 12 * static_cast<int>(variants.size()) + 10, left = 150, width = 480;
  cv::Mat img(40 + row * static_cast<int>(stages.size()) + 18 * static_cast<int>(variants.size()) + 10, left + width + 90, CV_8UC3,
              cv::Scalar(255, 255, 255));
  cv::putText(img, "median ms per stage (per task:variant)", {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  for (std::size_t s = 0; s < stages.size(); ++s) {
    const int y0 = 40 + static_cast<int>(s) * row;
    cv::putText(img, stages[s], {10, y0 + 12}, cv::FONT_HERSHEY_SIMPLEX, 0.42, {0, 0, 0}, 1, cv::LINE_AA);
    for (std::size_t k = 0; k < variants.size(); ++k) {
      const auto pos = variants[k].find(':');
      const json& st = sum["median_stage_ms"][variants[k].substr(0, pos)][variants[k].substr(pos + 1)];
      if (!st.contains(stages[s])) continue;
      const double m = st[stages[s]].get<double>();
      const int w = std::max(1, static_cast<int>(width * m / vmax)), y = y0 + 12 * static_cast<int>(k);
      cv::rectangle(img, {left, y}, {left + w, y + 10}, kColours[k % 7], cv::FILLED);
      cv::putText(img, fixed(m, 1), {left + w + 4, y + 9}, cv::FONT_HERSHEY_SIMPLEX, 0.33, {0, 0, 0}, 1, cv::LINE_AA);
    }
  }
  const int ly = 40 + row * static_cast<int>(stages.size());
  for (std::size_t k = 0; k < variants.size(); ++k) {
    cv::rectangle(img, {10, ly + 18 * static_cast<int>(k)}, {22, ly + 12 + 18 * static_cast<int>(k)}, kColours[k % 7], cv::FILLED);
    cv::putText(img, variants[k], {28, ly + 11 + 18 * static_cast<int>(k)}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  }
  cv::imwrite(file.string(), img);
}

std::vector<json> read_records(const fs::path& dir) {
  std::vector<fs::path> files;
  if (fs::is_directory(dir / "records"))
    for (const auto& e : fs::directory_iterator(dir / "records"))
      if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<json> out;
  for (const auto& f : files) {
    std::ifstream in(f);
    json j;
    try {
      in >> j;
    } catch (const json::exception& e) {
      throw InputError(f.string() + ": not a suite record: " + e.what());
    }
    out.push_back(j);
  }
  std::sort(out.begin(), out.end(), [](const json& a, const json& b) {
    return std::make_tuple(a["trial"].get<int>(), a["variant"].get<std::string>()) < std::make_tuple(b["trial"].get<int>(), b["variant"].get<std::string>());
  });
  return out;
}

void write_report(const Suite& s, const std::vector<json>& records, int trials_override, const json& settings, const fs::path& out_dir,
                  std::ostream& out) {
  json sum = summarise(s, records, trials_override);
  sum["settings"] = settings;
  std::ofstream(out_dir / "summary.json") << sum.dump(2) << "\n";
  const std::string md = markdown(s, sum);
  std::ofstream(out_dir / "summary.md") << md;
  success_png(s, sum, out_dir / "success.png");
  stages_png(sum, out_dir / "stages.png");
  out << md << "\nwrote " << (out_dir / "summary.md").string() << ", summary.json, success.png, stages.png, records/ (" << records.size()
      << " trials)\n";
}

void progress_bar(const std::string& name, int done, int total, double elapsed) {
  const int width = 30, filled = total ? width * done / total : width;
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(static_cast<std::size_t>(width), '.');
  const double eta = done ? elapsed / done * (total - done) : 0;
  std::fprintf(stderr, "\r[suite %s] [%s] %d/%d scenes  %.0f s elapsed, ETA %s   ", name.c_str(), bar.c_str(), done, total, elapsed,
               done ? (fixed(eta / 60, 1) + " min").c_str() : "?");
  std::fflush(stderr);
}

}  // namespace

void parse_shard(const std::string& text, int& index, int& count) {
  const auto slash = text.find('/');
  auto whole = [&](const std::string& x) {
    if (x.empty() || x.size() > 6 || !std::all_of(x.begin(), x.end(), [](char ch) { return ch >= '0' && ch <= '9'; }))
      throw Error("--shard must be I/N with whole numbers, 0 <= I < N (got '" + text + "')");
    return std::stoi(x);
  };
  if (slash == std::string::npos) throw Error("--shard must be I/N, 0 <= I < N (got '" + text + "')");
  index = whole(text.substr(0, slash));
  count = whole(text.substr(slash + 1));
  if (count < 1 || index >= count) throw Error("--shard must be I/N with 0 <= I < N (got '" + text + "')");
}

// The part of a suite a run covers: one task, some clothes (--task, --clothes).
void restrict_suite(Suite& s, const SuiteOptions& o) {
  if (!o.task.empty()) {
    std::string known;
    for (const auto& t : s.tasks) known += (known.empty() ? "" : ", ") + t.name;
    s.tasks.erase(std::remove_if(s.tasks.begin(), s.tasks.end(), [&](const Task& t) { return t.name != o.task; }), s.tasks.end());
    if (s.tasks.empty()) throw Error("suite '" + s.name + "' has no task '" + o.task + "'; its tasks: " + known);
  }
  if (!o.clothes.empty())
    for (auto& t : s.tasks) {
      for (const auto& c : o.clothes)
        if (std::find(t.clothes.begin(), t.clothes.end(), c) == t.clothes.end())
          throw Error("--clothes: task '" + t.name + "' of suite '" + s.name + "' has no cloth '" + c + "'");
      std::vector<std::string> kept;
      for (const auto& c : t.clothes)  // the suite's order, so seeds stay those of a full run
        if (std::find(o.clothes.begin(), o.clothes.end(), c) != o.clothes.end()) kept.push_back(c);
      t.clothes = kept;
    }
}

void run_suite(const SuiteOptions& o, std::ostream& out) {
  if (o.jobs < 1) throw Error("--jobs must be at least 1");
  Suite s = load_suite(o.suite);
  restrict_suite(s, o);
  // Check every descriptor before the first trial: a typo fails now, not an hour in.
  for (const auto& t : s.tasks)
    for (const auto& v : t.variants) {
      LoadOptions lo;
      lo.source_params = t.source;
      lo.source_params["cloth"] = t.clothes.front();
      lo.source_params["seed"] = std::to_string(t.first_seed);
      load_pipeline(v.pipeline, Registry::instance(), lo);
    }
  const fs::path out_dir = o.output_dir.empty() ? fs::path("bench") / s.name : fs::path(o.output_dir);
  fs::create_directories(out_dir / "records");
  std::vector<SceneTrial> mine;
  for (const auto& st : enumerate(s, o.trials))
    if (st.index % o.shard_count == o.shard_index) mine.push_back(st);
  const json settings = {{"suite_file", s.file}, {"trials_override", o.trials}, {"task", o.task}, {"clothes", o.clothes},
                         {"shard", std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count)}};
  std::ofstream(out_dir / "settings.json") << settings.dump(2) << "\n";
  const auto t0 = std::chrono::steady_clock::now();
  auto done_scenes = [&]() {
    int n = 0;
    for (const auto& st : mine) {
      const Task& t = s.tasks[st.task];
      n += fs::exists(out_dir / "records" / record_name(t, t.variants.back(), st));
    }
    return n;
  };
  auto work = [&](int job) {
    for (std::size_t i = static_cast<std::size_t>(job); i < mine.size(); i += static_cast<std::size_t>(o.jobs)) {
      const SceneTrial& st = mine[i];
      const Task& t = s.tasks[st.task];
      for (const auto& v : t.variants) {
        const json r = run_trial(s, t, v, st);
        const fs::path file = out_dir / "records" / record_name(t, v, st);
        std::ofstream(file.string() + ".part") << r.dump(1) << "\n";
        fs::rename(file.string() + ".part", file);  // whole records only, for the progress count and merges
      }
      if (o.progress) progress_bar(s.name, done_scenes(), static_cast<int>(mine.size()),
                                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  };
  if (const int failed = run_in_processes(o.jobs, work, "crease bench --suite"))
    throw Error(std::to_string(failed) + " of " + std::to_string(o.jobs) + " suite jobs failed (see above); the records written are kept in " +
                (out_dir / "records").string());
  if (o.progress) std::fprintf(stderr, "\n");
  // Only this run's trials: a folder reused for another shard or size is not mixed in.
  std::set<std::string> expected;
  for (const auto& st : mine)
    for (const auto& v : s.tasks[st.task].variants) expected.insert(record_name(s.tasks[st.task], v, st));
  std::vector<json> records;
  for (auto& r : read_records(out_dir)) {
    const Task& t = *std::find_if(s.tasks.begin(), s.tasks.end(), [&](const Task& x) { return x.name == r["task"]; });
    const Variant v{r["variant"].get<std::string>(), ""};
    const SceneTrial st{0, r["cloth"].get<std::string>(), r["seed"].get<std::uint64_t>(), r["trial"].get<int>()};
    if (expected.count(record_name(t, v, st))) records.push_back(r);
  }
  write_report(s, records, o.trials, settings, out_dir, out);
}

void merge_suite(const std::vector<std::string>& dirs, const std::string& output_dir, std::ostream& out) {
  if (dirs.empty()) throw Error("bench merge needs the shard folders");
  std::string suite_file, task;
  std::vector<std::string> clothes;
  int trials = -1;
  std::vector<json> records;
  std::set<std::string> seen;
  for (const auto& d : dirs) {
    std::ifstream in(fs::path(d) / "settings.json");
    if (!in) throw InputError(d + ": not a suite output (no settings.json)");
    json st;
    in >> st;
    if (suite_file.empty()) {
      suite_file = st["suite_file"].get<std::string>();
      trials = st["trials_override"].get<int>();
      task = st.value("task", "");
      clothes = st.value("clothes", std::vector<std::string>{});
    } else if (st["suite_file"] != suite_file || st["trials_override"].get<int>() != trials || st.value("task", "") != task ||
               st.value("clothes", std::vector<std::string>{}) != clothes) {
      throw InputError(d + ": a shard of another suite or size (" + st["suite_file"].get<std::string>() + ", trials " +
                       std::to_string(st["trials_override"].get<int>()) + ") than the first (" + suite_file + ", trials " + std::to_string(trials) + ")");
    }
    for (auto& r : read_records(d)) {
      const std::string id = r["task"].get<std::string>() + "/" + r["variant"].get<std::string>() + "/" + std::to_string(r["trial"].get<int>());
      if (!seen.insert(id).second) throw InputError(d + ": trial " + id + " is in two shards");
      records.push_back(r);
    }
  }
  Suite s = load_suite(suite_file);
  SuiteOptions part;
  part.task = task;
  part.clothes = clothes;
  restrict_suite(s, part);
  std::size_t expected = 0;
  for (const auto& st : enumerate(s, trials)) expected += s.tasks[st.task].variants.size();
  if (records.size() != expected)
    throw InputError("the shards hold " + std::to_string(records.size()) + " of the suite's " + std::to_string(expected) + " trials: a shard is missing or unfinished");
  std::sort(records.begin(), records.end(), [](const json& a, const json& b) {
    return std::make_tuple(a["trial"].get<int>(), a["variant"].get<std::string>()) < std::make_tuple(b["trial"].get<int>(), b["variant"].get<std::string>());
  });
  const fs::path out_dir(output_dir);
  fs::create_directories(out_dir / "records");
  for (const auto& r : records) {
    const Task& t = *std::find_if(s.tasks.begin(), s.tasks.end(), [&](const Task& x) { return x.name == r["task"]; });
    const SceneTrial st{0, r["cloth"].get<std::string>(), r["seed"].get<std::uint64_t>(), r["trial"].get<int>()};
    std::ofstream(out_dir / "records" / record_name(t, {r["variant"].get<std::string>(), ""}, st)) << r.dump(1) << "\n";
  }
  const json settings = {{"suite_file", suite_file}, {"trials_override", trials}, {"task", task}, {"clothes", clothes}, {"shard", "merged from " + std::to_string(dirs.size())}};
  std::ofstream(out_dir / "settings.json") << settings.dump(2) << "\n";
  write_report(s, records, trials, settings, out_dir, out);
}

}  // namespace crease
