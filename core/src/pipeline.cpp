// Descriptor loading and validation. Strict both ways (Drake style): an unknown key and a
// missing key are errors. Every problem is collected with its file:line:column, then thrown
// together (MoveIt Task Constructor style) so one run shows them all.
#include <crease/pipeline.hpp>
#include <crease/yaml.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <cmath>
#include <optional>
#include <set>
#include <yaml-cpp/yaml.h>

namespace fs = std::filesystem;

namespace crease {
namespace {

struct Parser {
  Registry& registry;
  std::vector<Diagnostic> diags;
  bool some_plugin_failed = false;

  Diagnostic& add(const std::string& file, const YAML::Mark& m, std::string stage, std::string plugin,
                  std::string key, std::string msg) {
    Diagnostic d;
    d.file = file;
    if (!m.is_null()) {
      d.line = m.line + 1;
      d.column = m.column + 1;
    }
    d.stage_id = std::move(stage);
    d.plugin = std::move(plugin);
    d.key = std::move(key);
    d.message = std::move(msg);
    diags.push_back(d);
    return diags.back();
  }

  // Checks a map's keys against the allowed set; reports unknown ones and missing required ones.
  void check_keys(const std::string& file, const YAML::Node& map, const std::set<std::string>& allowed,
                  const std::set<std::string>& required, const std::string& stage, const std::string& plugin,
                  const std::string& what) {
    for (auto it = map.begin(); it != map.end(); ++it) {
      if (!it->first.IsScalar()) {
        add(file, it->first.Mark(), stage, plugin, "", "a key in " + what + " must be a plain name, not a map or a list");
        continue;
      }
      const std::string k = it->first.Scalar();
      if (!allowed.count(k)) {
        std::string known;
        for (const auto& a : allowed) known += (known.empty() ? "" : ", ") + a;
        add(file, it->first.Mark(), stage, plugin, k, "unknown key in " + what + " (allowed: " + known + ")");
      }
    }
    for (const auto& r : required)
      if (!map[r]) add(file, map.Mark(), stage, plugin, r, "missing required key in " + what);
  }

  static bool parse_bool(const std::string& s, bool& out) { return yaml::parse_bool(s, out); }
  static bool parse_int(const std::string& s, long long& out) { return yaml::parse_integer(s, out); }
  static bool parse_real(const std::string& s, double& out) { return yaml::parse_real(s, out); }

  // A string-valued key (plugin, id, include, wiring): present, a scalar, not empty.
  std::optional<std::string> text(const std::string& file, const YAML::Node& map, const std::string& key,
                                  const std::string& stage, const std::string& plugin) {
    const YAML::Node n = map[key];
    if (!n) return std::nullopt;
    if (!n.IsScalar() || n.Scalar().empty()) {
      add(file, n.Mark(), stage, plugin, key, std::string("expected a non-empty string, got ") +
          (n.IsMap() ? "a map" : n.IsSequence() ? "a list" : n.IsNull() ? "nothing (null)" : "an empty string"));
      return std::nullopt;
    }
    return n.Scalar();
  }
  // A map key as text, or a diagnostic when it is a map or a list.
  std::optional<std::string> key_text(const std::string& file, const YAML::Node& k, const std::string& stage,
                                      const std::string& plugin) {
    if (k.IsScalar()) return k.Scalar();
    add(file, k.Mark(), stage, plugin, "", "a key must be a plain name, not a map or a list");
    return std::nullopt;
  }

  // YAML -> typed value per the spec; "" on success, else what is wrong.
  static std::string convert(const ParamSpec& spec, const YAML::Node& n, ParamValue& out) {
    if (spec.type == ParamType::real_list) {
      if (!n.IsSequence()) return std::string("expected a list of real numbers, got ") + (n.IsMap() ? "a map" : "a scalar");
      std::vector<double> v;
      for (const auto& e : n) {
        double d;
        if (!e.IsScalar() || !parse_real(e.Scalar(), d)) return "expected a list of finite real numbers";
        v.push_back(d);
      }
      out = v;
      return "";
    }
    if (!n.IsScalar()) return std::string("expected a ") + param_type_name(spec.type) + ", got a " + (n.IsMap() ? "map" : "list");
    const std::string& s = n.Scalar();
    switch (spec.type) {
      case ParamType::boolean: {
        bool b;
        if (!parse_bool(s, b)) return "expected a bool (true/false), got '" + s + "'";
        out = b;
        return "";
      }
      case ParamType::integer: {
        long long i;
        if (!parse_int(s, i)) {
          double d;
          if (parse_real(s, d) && d == std::floor(d)) return "the integer '" + s + "' is out of the 64-bit range";
          return "expected an integer, got '" + s + "'";
        }
        out = i;
        return "";
      }
      case ParamType::real: {
        double d;
        if (!parse_real(s, d)) return "expected a finite real number, got '" + s + "'";
        out = d;
        return "";
      }
      case ParamType::text:
        out = s;
        return "";
      default: return "unsupported parameter type";
    }
  }

  // Params of one stage: declared ones from YAML (checked) or defaults; unknown/missing reported.
  ParamValues parse_params(const std::string& file, const YAML::Node& params, const YAML::Node& overrides,
                           const std::string& overrides_file, const LoadedPlugin& p, const std::string& stage) {
    ParamValues values;
    std::set<std::string> reported;  // a parameter with a bad value is not "missing" too
    std::map<std::string, const ParamSpec*> specs;
    for (const auto& s : p.info.params) specs[s.name] = &s;
    auto take = [&](const std::string& f, const YAML::Node& map) {
      if (!map || map.IsNull()) return;
      if (!map.IsMap()) {
        add(f, map.Mark(), stage, p.info.name, "params", "expected a map of parameter: value");
        return;
      }
      for (auto it = map.begin(); it != map.end(); ++it) {
        auto key = key_text(f, it->first, stage, p.info.name);
        if (!key) continue;
        const std::string k = *key;
        auto sp = specs.find(k);
        if (sp == specs.end()) {
          std::vector<std::string> known;
          for (const auto& [n, s] : specs) known.push_back(n);
          std::string msg = "unknown parameter";
          auto near = nearest_name(k, known);
          if (!near.empty()) msg += " (did you mean '" + near + "'?)";
          msg += "; declared:";
          for (const auto& n : known) msg += " " + n;
          if (known.empty()) msg += " none";
          add(f, it->first.Mark(), stage, p.info.name, k, msg);
          continue;
        }
        ParamValue v;
        std::string err = convert(*sp->second, it->second, v);
        if (err.empty()) err = check_param_value(*sp->second, v);
        if (!err.empty()) {
          add(f, it->second.Mark(), stage, p.info.name, k, err);
          reported.insert(k);
          continue;
        }
        if (sp->second->type == ParamType::real && std::holds_alternative<long long>(v))
          v = static_cast<double>(std::get<long long>(v));
        values.set(k, v);
      }
    };
    take(file, params);
    take(overrides_file, overrides);
    for (const auto& s : p.info.params) {
      if (values.has(s.name) || reported.count(s.name)) continue;
      if (s.default_value) values.set(s.name, *s.default_value);
      else add(file, params ? params.Mark() : YAML::Mark::null_mark(), stage, p.info.name, s.name,
               "missing required parameter (" + std::string(param_type_name(s.type)) + "): " + s.doc);
    }
    return values;
  }

  const LoadedPlugin* load_plugin(const std::string& file, const YAML::Node& node, const std::string& stage,
                                  const std::string& name) {
    try {
      return &registry.load(name);
    } catch (const UnknownPluginError& e) {
      some_plugin_failed = true;
      std::string msg = e.what();
      if (!registry.problems().empty()) {
        msg += "; and some manifests could not be used:";
        for (const auto& p : registry.problems()) msg += "\n    " + p;
      }
      add(file, node.Mark(), stage, name, "plugin", msg);
      return nullptr;
    } catch (const Error& e) {
      some_plugin_failed = true;
      add(file, node.Mark(), stage, name, "plugin", e.what());
      return nullptr;
    }
  }
};

struct RawStage {
  std::string file;
  YAML::Node node;
  YAML::Node overrides;  // params overrides from an include
  std::string overrides_file;
};

// Bounds on includes: a chain may nest 8 deep, and a descriptor may expand to at most 256
// includes in all (a file that includes another several times, which includes another several
// times, grows exponentially long before any depth limit).
constexpr int kMaxIncludeDepth = 8;
constexpr int kMaxIncludes = 256;

struct IncludeState {
  std::vector<std::string> chain;  // canonical paths, outermost first
  int total = 0;
  bool cap_reported = false;
};

void collect_stages(Parser& P, const std::string& file, const YAML::Node& list, std::vector<RawStage>& out,
                    IncludeState& inc_state, std::map<std::string, std::pair<std::string, YAML::Node>>& overrides) {
  if (!list || !list.IsSequence()) {
    P.add(file, list ? list.Mark() : YAML::Mark::null_mark(), "", "", "stages", "expected a list of stages");
    return;
  }
  for (const auto& item : list) {
    if (!item.IsMap()) {
      P.add(file, item.Mark(), "", "", "stages", "each stage must be a map with 'plugin' (or an 'include')");
      continue;
    }
    if (item["include"]) {
      P.check_keys(file, item, {"include", "params"}, {"include"}, "", "", "an include");
      auto rel = P.text(file, item, "include", "", "");
      if (!rel) continue;
      fs::path inc = fs::path(file).parent_path() / *rel;
      std::error_code ec;
      std::string canon = fs::weakly_canonical(inc, ec).string();
      if (ec) canon = inc.lexically_normal().string();
      if (std::find(inc_state.chain.begin(), inc_state.chain.end(), canon) != inc_state.chain.end()) {
        std::string cycle;
        for (const auto& c : inc_state.chain) cycle += fs::path(c).filename().string() + " -> ";
        P.add(file, item["include"].Mark(), "", "", "include", "include cycle: " + cycle + fs::path(canon).filename().string());
        continue;
      }
      if (static_cast<int>(inc_state.chain.size()) > kMaxIncludeDepth) {
        P.add(file, item["include"].Mark(), "", "", "include", "includes nested deeper than " + std::to_string(kMaxIncludeDepth));
        continue;
      }
      if (++inc_state.total > kMaxIncludes) {
        if (!inc_state.cap_reported)
          P.add(file, item["include"].Mark(), "", "", "include", "more than " + std::to_string(kMaxIncludes) +
                " includes in all (files included many times over)");
        inc_state.cap_reported = true;
        continue;
      }
      yaml::Checker loader(file);
      YAML::Node doc = loader.load(inc.string(), file, item["include"].Mark());
      if (!loader.ok()) {
        for (auto d : loader.diagnostics()) P.diags.push_back(d);
        continue;
      }
      if (item["params"]) {
        if (!item["params"].IsMap())
          P.add(file, item["params"].Mark(), "", "", "params", "expected a map of stage id: {param: value}");
        else
          for (auto it = item["params"].begin(); it != item["params"].end(); ++it)
            if (auto k = P.key_text(file, it->first, "", "")) overrides[*k] = {file, it->second};
      }
      if (!doc.IsMap()) {
        P.add(inc.string(), doc.Mark(), "", "", "", "an included file must be a map with 'stages'");
        continue;
      }
      P.check_keys(inc.string(), doc, {"stages", "description"}, {"stages"}, "", "", "an included stage list");
      inc_state.chain.push_back(canon);
      collect_stages(P, inc.string(), doc["stages"], out, inc_state, overrides);
      inc_state.chain.pop_back();
      continue;
    }
    out.push_back(RawStage{file, item, {}, {}});
  }
}


// The descriptor loader, in three steps over one set of diagnostics:
//  parse  - the header, the robot, the source, and each stage's id, plugin and parameters;
//  wire   - each stage's inputs to earlier outputs (explicitly or by port name), fallbacks, outputs;
//  select - which outputs are the result (the grasp, the candidates).
// Every problem found is collected and thrown together when the three are done.
class DescriptorLoader {
 public:
  DescriptorLoader(const std::string& path, Registry& registry, const LoadOptions& options)
      : path(path), registry(registry), options(options), P{registry, {}, false} {}

  PipelineSpec load() {
    spec.file = path;
    yaml::Checker loader(path);
    root = loader.load(path);
    loader.throw_if_any();
    if (!root.IsMap()) {
      P.add(path, root.Mark(), "", "", "", "a pipeline descriptor must be a YAML map");
      throw ConfigError(P.diags);
    }
    parse();
    wire();
    select();
    if (!P.diags.empty()) throw ConfigError(P.diags);
    return spec;
  }

 private:
  struct ParsedStage {
    RawStage raw;
    StageSpec st;
  };
  const std::string& path;
  Registry& registry;
  const LoadOptions& options;
  Parser P;
  PipelineSpec spec;
  YAML::Node root;
  // Outputs produced so far: key -> type, and port name -> latest key (default wiring).
  std::map<std::string, PortType> produced;
  std::map<std::string, std::string> latest_by_port;
  std::set<std::string> ids;
  std::set<std::string> failed_ids;
  std::map<std::string, std::pair<std::string, YAML::Node>> overrides;  // include params, by stage id
  std::set<std::string> used_overrides;
  std::vector<ParsedStage> parsed;

  void bind_outputs(StageSpec& st) {
    for (const auto& o : st.loaded->info.outputs) {
      std::string key = st.id + "." + o.name;
      st.binding.outputs[o.name] = {key, o.type};
      produced[key] = o.type;
      latest_by_port[o.name] = key;
    }
  }

  // ------------------------------------------------------------------ parse
  void parse() {
    P.check_keys(path, root, {"crease", "name", "description", "source", "sensor", "robot", "stages", "outputs"},
                 {"crease", "name", "stages"}, "", "", "the pipeline");
    // Frames come from `sensor:` (a camera that describes itself) or `source:` (any source).
    const char* source_key = root["sensor"] ? "sensor" : "source";
    if (root["sensor"] && root["source"])
      P.add(path, root["sensor"].Mark(), "", "", "sensor", "give either 'sensor:' or 'source:', not both");
    else if (!root["sensor"] && !root["source"] && !options.input_override)
      P.add(path, root.Mark(), "", "", "source", "missing required key (a 'source:' or a 'sensor:' gives the frames)");
    if (auto v = P.text(path, root, "crease", "", ""); v && *v != "1")
      P.add(path, root["crease"].Mark(), "", "", "crease", "unsupported descriptor format version '" + *v +
            "' (this crease reads version 1)");
    if (auto v = P.text(path, root, "name", "", "")) spec.name = *v;
    if (root["description"] && root["description"].IsScalar()) spec.description = root["description"].Scalar();

    // Robot: created before every stage, which gets it through Stage::connect.
    if (YAML::Node rob = root["robot"]) {
      if (!rob.IsMap()) {
        P.add(path, rob.Mark(), "robot", "", "robot", "expected a map with 'plugin' and 'params'");
      } else {
        P.check_keys(path, rob, {"plugin", "params"}, {"plugin"}, "robot", "", "the robot");
        spec.robot.id = "robot";
        spec.robot.file = path;
        spec.robot.line = rob.Mark().line + 1;
        spec.robot.column = rob.Mark().column + 1;
        if (auto plugin = P.text(path, rob, "plugin", "robot", "")) {
          spec.robot.plugin = *plugin;
          if (!registry.has(*plugin)) {
            std::string known;
            for (const auto& n : registry.names(PluginKind::robot)) known += (known.empty() ? "" : ", ") + n;
            P.add(path, rob["plugin"].Mark(), "robot", *plugin, "plugin",
                  "unknown robot '" + *plugin + "'; known robots: " + (known.empty() ? "none" : known) +
                      " (a robot plugin has kind robot; `crease plugins` lists them)");
          } else if ((spec.robot.loaded = P.load_plugin(path, rob["plugin"], "robot", *plugin))) {
            if (spec.robot.loaded->info.kind != PluginKind::robot) {
              P.add(path, rob["plugin"].Mark(), "robot", *plugin, "plugin",
                    std::string("plugin is a ") + plugin_kind_name(spec.robot.loaded->info.kind) + ", not a robot");
              spec.robot.loaded = nullptr;
            } else {
              spec.robot.params = P.parse_params(path, rob["params"], {}, "", *spec.robot.loaded, "robot");
              spec.robot.binding.stage_id = "robot";
              spec.robot.binding.plugin = *plugin;
              // Every robot gives the frame its camera pose (Pipeline::next writes it).
              spec.robot.binding.outputs["camera_pose"] = {"robot.camera_pose", PortType::transform};
              produced["robot.camera_pose"] = PortType::transform;
              latest_by_port["camera_pose"] = "robot.camera_pose";
            }
          }
        }
        ids.insert("robot");
      }
    }

    // Source.
    YAML::Node src = root[source_key];
    if (options.input_override) {
      // --input reads with the file source. A descriptor whose source reads recordings from a
      // `path` itself (file, rosbag) keeps it and its other parameters (max_points, topic, ...).
      YAML::Node n;
      bool own = false;
      if (src && src.IsMap() && src["plugin"] && src["plugin"].IsScalar() && registry.has(src["plugin"].Scalar())) {
        try {
          for (const auto& param : registry.load(src["plugin"].Scalar()).info.params)
            own |= param.name == "path" && param.type == ParamType::text;
        } catch (const Error&) {  // reported where the source is loaded below
        }
      }
      if (own) n = YAML::Clone(src);
      else n["plugin"] = "file";
      if (!n["params"] || !n["params"].IsMap()) n["params"] = YAML::Node(YAML::NodeType::Map);
      n["params"]["path"] = *options.input_override;
      src = n;
    }
    if (!options.source_params.empty() && src && src.IsMap()) {
      src = YAML::Clone(src);
      for (const auto& [k, v] : options.source_params) src["params"][k] = v;
    }
    if (src && src.IsMap()) {
      P.check_keys(path, src, {"id", "plugin", "params"}, {"plugin"}, source_key, "", std::string("the ") + source_key);
      spec.source.id = P.text(path, src, "id", "source", "").value_or("source");
      spec.source.file = path;
      spec.source.line = src.Mark().line + 1;
      spec.source.column = src.Mark().column + 1;
      if (auto plugin = P.text(path, src, "plugin", spec.source.id, "")) {
        spec.source.plugin = *plugin;
        spec.source.loaded = P.load_plugin(path, src["plugin"], spec.source.id, spec.source.plugin);
        if (spec.source.loaded) {
          const PluginKind kind = spec.source.loaded->info.kind;
          const bool as_sensor = std::string(source_key) == "sensor" && !options.input_override;
          if (as_sensor ? kind != PluginKind::sensor : kind != PluginKind::source && kind != PluginKind::sensor) {
            P.add(path, src["plugin"].Mark(), spec.source.id, spec.source.plugin, "plugin",
                  std::string("plugin is a ") + plugin_kind_name(kind) + ", not a " + (as_sensor ? "sensor" : "source") +
                      (as_sensor && kind == PluginKind::source ? " (a plain source goes under 'source:')" : ""));
            spec.source.loaded = nullptr;
          } else {
            spec.source.params = P.parse_params(path, src["params"], {}, "", *spec.source.loaded, spec.source.id);
            spec.source.binding.stage_id = spec.source.id;
            spec.source.binding.plugin = spec.source.plugin;
            bind_outputs(spec.source);
          }
        }
      }
      ids.insert(spec.source.id);
    } else if (root[source_key]) {
      P.add(path, root[source_key].Mark(), "", "", source_key, "expected a map with 'plugin' and 'params'");
    }

    // Stages, with includes expanded in place.
    std::vector<RawStage> raw;
    IncludeState includes;
    {
      std::error_code ec;
      auto canon = fs::weakly_canonical(path, ec).string();
      includes.chain.push_back(ec ? path : canon);
    }
    if (root["stages"]) collect_stages(P, path, root["stages"], raw, includes, overrides);

    for (auto& r : raw) {
      const YAML::Node& n = r.node;
      StageSpec st;
      st.file = r.file;
      st.line = n.Mark().line + 1;
      st.column = n.Mark().column + 1;
      st.plugin = P.text(r.file, n, "plugin", "", "").value_or("");
      const auto given_id = P.text(r.file, n, "id", "", st.plugin);
      st.id = given_id.value_or(n["id"] ? "" : st.plugin);
      P.check_keys(r.file, n, {"id", "plugin", "params", "inputs", "fallback_for"}, {"plugin"}, st.id, st.plugin, "a stage");
      if (st.plugin.empty() || st.id.empty()) continue;  // reported above
      // Stage ids name output keys (id.port) and debug-picture files: a plain name only.
      const bool plain = std::all_of(st.id.begin(), st.id.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
      });
      if (!plain) {
        P.add(r.file, n["id"] ? n["id"].Mark() : n["plugin"].Mark(), st.id, st.plugin, "id",
              std::string("a stage id may hold letters, digits, '_' and '-' only") +
                  (given_id ? "" : "; this stage has no 'id', so its plugin name was used: give it an 'id'"));
        continue;
      }
      if (!ids.insert(st.id).second) {
        P.add(r.file, n["id"] ? n["id"].Mark() : n.Mark(), st.id, st.plugin, "id",
              "duplicate stage id (give each stage a unique 'id')");
        continue;
      }
      st.loaded = P.load_plugin(r.file, n["plugin"], st.id, st.plugin);
      if (!st.loaded) {
        failed_ids.insert(st.id);
        continue;
      }
      if (st.loaded->info.kind == PluginKind::source || st.loaded->info.kind == PluginKind::sensor ||
          st.loaded->info.kind == PluginKind::robot) {
        const bool robot = st.loaded->info.kind == PluginKind::robot;
        P.add(r.file, n["plugin"].Mark(), st.id, st.plugin, "plugin",
              std::string("a ") + plugin_kind_name(st.loaded->info.kind) + " plugin can only be used under '" +
                  (robot ? "robot:" : st.loaded->info.kind == PluginKind::sensor ? "sensor:' or 'source:" : "source:") + "'");
        failed_ids.insert(st.id);
        continue;
      }
      if (st.loaded->info.needs_robot && !spec.robot.loaded && spec.robot.plugin.empty()) {
        std::string known;
        for (const auto& name : registry.names(PluginKind::robot)) known += (known.empty() ? "" : ", ") + name;
        P.add(r.file, n["plugin"].Mark(), st.id, st.plugin, "plugin",
              "this stage drives an arm: the descriptor needs a 'robot:' (known robots: " + (known.empty() ? "none" : known) +
                  "), for example `robot: {plugin: baxter}`");
      }
      YAML::Node ov;
      std::string ov_file;
      if (auto it = overrides.find(st.id); it != overrides.end()) {
        ov_file = it->second.first;
        ov = it->second.second;
        used_overrides.insert(st.id);
      }
      st.params = P.parse_params(r.file, n["params"], ov, ov_file, *st.loaded, st.id);
      st.binding.stage_id = st.id;
      st.binding.plugin = st.plugin;
      parsed.push_back({r, std::move(st)});
    }
  }

  // ------------------------------------------------------------------ wire
  void wire() {
    for (auto& ps : parsed) {
      const RawStage& r = ps.raw;
      const YAML::Node& n = r.node;
      StageSpec st = std::move(ps.st);
      // Inputs: explicit wiring first, then by port name from the latest earlier producer.
      std::map<std::string, YAML::Node> explicit_inputs;
      if (n["inputs"]) {
        if (!n["inputs"].IsMap()) P.add(r.file, n["inputs"].Mark(), st.id, st.plugin, "inputs", "expected a map of port: stage.port");
        else
          for (auto it = n["inputs"].begin(); it != n["inputs"].end(); ++it) {
            auto port_key = P.key_text(r.file, it->first, st.id, st.plugin);
            if (!port_key) continue;
            const std::string port_name = *port_key;
            if (!it->second.IsScalar() || it->second.Scalar().empty()) {
              P.add(r.file, it->second.Mark(), st.id, st.plugin, "inputs." + port_name, "expected 'stage_id.port'");
              continue;
            }
            bool declared = false;
            for (const auto& i : st.loaded->info.inputs) declared |= i.name == port_name;
            if (!declared) {
              std::string known;
              for (const auto& i : st.loaded->info.inputs) known += " " + i.name;
              P.add(r.file, it->first.Mark(), st.id, st.plugin, "inputs." + port_name,
                    "the plugin has no input port of this name; its inputs are:" + (known.empty() ? " none" : known));
              continue;
            }
            explicit_inputs[port_name] = it->second;
          }
      }
      for (const auto& in : st.loaded->info.inputs) {
        std::string key;
        if (auto e = explicit_inputs.find(in.name); e != explicit_inputs.end()) {
          key = e->second.Scalar();
          auto producer = key.substr(0, key.find('.'));
          if (failed_ids.count(producer)) continue;  // already reported
          auto pr = produced.find(key);
          if (pr == produced.end()) {
            std::string avail;
            for (const auto& [k, t] : produced)
              if (t == in.type) avail += " " + k;
            P.add(r.file, e->second.Mark(), st.id, st.plugin, "inputs." + in.name,
                  "'" + key + "' is not an output of an earlier stage (use stage_id.port); earlier outputs of type " +
                      port_type_name(in.type) + ":" + (avail.empty() ? " none" : avail));
            continue;
          }
          if (pr->second != in.type) {
            P.add(r.file, e->second.Mark(), st.id, st.plugin, "inputs." + in.name,
                  std::string("type mismatch: input '") + in.name + "' is a " + port_type_name(in.type) + " but '" +
                      key + "' is a " + port_type_name(pr->second));
            continue;
          }
        } else if (auto l = latest_by_port.find(in.name); l != latest_by_port.end()) {
          key = l->second;
          if (produced[key] != in.type) {
            P.add(r.file, n.Mark(), st.id, st.plugin, "inputs." + in.name,
                  std::string("type mismatch: input '") + in.name + "' is a " + port_type_name(in.type) +
                      " but the latest output of that name, '" + key + "', is a " + port_type_name(produced[key]) +
                      "; wire it explicitly with inputs: {" + in.name + ": stage.port}");
            continue;
          }
        } else if (!in.optional) {
          if (!P.some_plugin_failed)
            P.add(r.file, n.Mark(), st.id, st.plugin, "inputs." + in.name,
                  std::string("input port '") + in.name + "' (" + port_type_name(in.type) +
                      ") is not connected: no earlier stage outputs '" + in.name +
                      "'; wire it with inputs: {" + in.name + ": stage.port}");
          continue;
        }
        st.binding.inputs[in.name] = {key, in.type};
      }
      if (n["fallback_for"]) {
        // Stands in for an earlier stage: same output keys, each port of the same type.
        st.fallback_for = P.text(r.file, n, "fallback_for", st.id, st.plugin).value_or("");
        if (st.fallback_for.empty()) continue;  // reported
        const StageSpec* target = nullptr;
        for (const auto& e : spec.stages)
          if (e.id == st.fallback_for) target = &e;
        if (!target) {
          std::string known;
          for (const auto& e : spec.stages) known += (known.empty() ? "" : ", ") + e.id;
          P.add(r.file, n["fallback_for"].Mark(), st.id, st.plugin, "fallback_for",
                "'" + st.fallback_for + "' is not an earlier stage (earlier stages: " + (known.empty() ? "none" : known) + ")");
          continue;
        }
        if (!target->fallback_for.empty()) {
          P.add(r.file, n["fallback_for"].Mark(), st.id, st.plugin, "fallback_for", "'" + st.fallback_for + "' is itself a fallback");
          continue;
        }
        bool ok = true;
        for (const auto& o : st.loaded->info.outputs) {
          auto t = target->binding.outputs.find(o.name);
          if (t == target->binding.outputs.end() || t->second.type != o.type) {
            P.add(r.file, n["fallback_for"].Mark(), st.id, st.plugin, "fallback_for",
                  "output '" + o.name + "' (" + port_type_name(o.type) + ") has no port of that name and type on '" + st.fallback_for + "'");
            ok = false;
            continue;
          }
          st.binding.outputs[o.name] = t->second;
        }
        if (!ok) continue;
      } else {
        bind_outputs(st);
      }
      spec.stages.push_back(std::move(st));
    }
    for (const auto& [id, ov] : overrides)
      if (!used_overrides.count(id))
        P.add(ov.first, ov.second.Mark(), id, "", "params", "parameter override for a stage id that the include does not define");
  }

  // ------------------------------------------------------------------ select
  void select() {
    // Which outputs are the result: the grasp of the last stage that outputs one (the selector,
    // or a planner that says which grasp it executed); the candidates are what the first of them
    // (the selector) chose from (its pose-list input), else the last pose list made before it.
    // Never a later stage's pose list (a planner's tool path).
    const StageSpec* grasp_stage = nullptr;
    for (const auto& st : spec.stages)
      for (const auto& o : st.loaded->info.outputs) {
        if (!st.fallback_for.empty()) continue;  // writes its target's keys
        if (o.type == PortType::grasp) {
          spec.grasp_key = st.id + "." + o.name;
          if (!grasp_stage) grasp_stage = &st;
        }
      }
    if (grasp_stage) {
      for (const auto& [port, in] : grasp_stage->binding.inputs)
        if (in.type == PortType::pose_list) spec.candidates_key = in.key;
      if (spec.candidates_key.empty())
        for (const auto& st : spec.stages) {
          if (&st == grasp_stage) break;
          for (const auto& o : st.loaded->info.outputs)
            if (o.type == PortType::pose_list && st.fallback_for.empty()) spec.candidates_key = st.id + "." + o.name;
        }
    }
    if (auto out = root["outputs"]) {
      if (!out.IsMap()) P.add(path, out.Mark(), "", "", "outputs", "expected a map with 'grasp' and/or 'candidates'");
      else {
        P.check_keys(path, out, {"grasp", "candidates"}, {}, "", "", "outputs");
        auto pick = [&](const char* k, PortType t, std::string& dst) {
          if (!out[k]) return;
          auto value = P.text(path, out, k, "", "");
          if (!value) return;
          const std::string key = *value;
          auto pr = produced.find(key);
          if (pr == produced.end()) P.add(path, out[k].Mark(), "", "", std::string("outputs.") + k, "'" + key + "' is not a stage output");
          else if (pr->second != t)
            P.add(path, out[k].Mark(), "", "", std::string("outputs.") + k,
                  "'" + key + "' is a " + port_type_name(pr->second) + ", expected a " + port_type_name(t));
          else dst = key;
        };
        pick("grasp", PortType::grasp, spec.grasp_key);
        pick("candidates", PortType::pose_list, spec.candidates_key);
      }
    }
  }
};
}  // namespace

PipelineSpec load_pipeline(const std::string& path, Registry& registry, const LoadOptions& options) {
  try {
    return DescriptorLoader(path, registry, options).load();
  } catch (const YAML::Exception& e) {  // a yaml-cpp check missed above: still a ConfigError with a position
    Diagnostic d;
    d.file = path;
    if (!e.mark.is_null()) d.line = e.mark.line + 1, d.column = e.mark.column + 1;
    d.message = "invalid descriptor: " + e.msg;
    throw ConfigError({d});
  }
}

Pipeline::Pipeline(PipelineSpec spec) : Pipeline(std::move(spec), nullptr, false) {}

Pipeline::Pipeline(PipelineSpec spec, std::shared_ptr<Source> camera) : Pipeline(std::move(spec), std::move(camera), true) {}

Pipeline::Pipeline(PipelineSpec spec, std::shared_ptr<Source> camera, bool supplied) : spec_(std::move(spec)) {
  if (supplied && !camera) throw Error("Pipeline: the camera supplied in place of source '" + spec_.source.id + "' is null");
  std::vector<Diagnostic> diags;
  auto fail = [&](const StageSpec& st, const std::string& msg) {
    Diagnostic d;
    d.file = st.file;
    d.line = st.line;
    d.column = st.column;
    d.stage_id = st.id;
    d.plugin = st.plugin;
    d.key = "params";
    d.message = msg;
    diags.push_back(d);
  };
  if (spec_.robot.loaded) {
    try {
      robot_ = spec_.robot.loaded->create_robot();
      robot_->configure(spec_.robot.params);
      hardware_.robot = robot_.get();
    } catch (const std::exception& e) {
      fail(spec_.robot, std::string("configure failed: ") + e.what());
    }
  }
  try {
    if (camera) {
      source_ = std::move(camera);  // configured by the application
    } else {
      source_ = spec_.source.loaded->create_source();
      source_->configure(spec_.source.params);
    }
    hardware_.camera = source_->camera();
  } catch (const InputError& e) {
    // The input (a file, a folder, a device) is wrong, not the descriptor: exit 3, not 2.
    throw InputError("source '" + spec_.source.id + "' (" + spec_.source.plugin + "): " + e.what());
  } catch (const std::exception& e) {
    fail(spec_.source, std::string("configure failed: ") + e.what());
  }
  for (const auto& st : spec_.stages) {
    try {
      auto s = st.loaded->create_stage();
      s->connect(hardware_);
      s->configure(st.params);
      stages_.push_back(s);
    } catch (const std::exception& e) {
      fail(st, std::string("configure failed: ") + e.what());
    }
  }
  if (!diags.empty()) throw ConfigError(diags);
}

bool Pipeline::next(Frame& frame) {
  frame = Frame();
  Cloud cloud;
  auto t0 = std::chrono::steady_clock::now();
  bool got;
  try {
    got = source_->next(cloud);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError("source '" + spec_.source.id + "' (" + spec_.source.plugin + "): " + e.what());
  }
  if (!got) return false;
  fill_frame(frame, std::move(cloud), Eigen::Isometry3d::Identity());
  frame.name = source_->frame_name();
  double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  frame.timings.push_back({spec_.source.id, ms});
  return true;
}

void Pipeline::fill_frame(Frame& frame, Cloud&& cloud, const Eigen::Isometry3d& X_moved) {
  cloud.check();
  frame.put(spec_.source.id + ".cloud", std::move(cloud));
  if (spec_.source.binding.outputs.count("scene"))
    if (auto scene = source_->scene()) frame.put(spec_.source.id + ".scene", std::move(*scene));
  if (robot_) {  // where the camera was when the frame was taken (observation pose + hand-eye)
    Transform X;
    X.X = robot_->camera_in_base() * X_moved;
    X.parent = robot_->arm().robot + "_base";
    X.child = hardware_.camera ? hardware_.camera->frame_id : std::string("camera");
    frame.put("robot.camera_pose", std::move(X));
  }
}

void Pipeline::process(Frame& frame, const std::string& debug_dir) {
  process_view(frame, debug_dir);
  // A stage asked to look again: the source moves its camera (if it can) and every stage runs on
  // the new view. The camera's motions add up; the frame keeps its name and its earlier timings.
  Eigen::Isometry3d X_moved = Eigen::Isometry3d::Identity();
  while (frame.look_request && frame.looks < kMaxLooks) {
    const Eigen::Isometry3d X_SN = *frame.look_request;
    Cloud cloud;
    auto t0 = std::chrono::steady_clock::now();
    bool moved;
    try {
      moved = source_->look_again(X_SN, cloud);
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      throw InputError("source '" + spec_.source.id + "' (" + spec_.source.plugin + ") could not look again: " + e.what());
    }
    if (!moved) return;  // a file or a fixed camera: the frame keeps the stage's status (look_again, or its verdict)
    X_moved = X_moved * X_SN;
    Frame next;
    next.name = frame.name;
    next.looks = frame.looks + 1;
    next.timings = frame.timings;
    fill_frame(next, std::move(cloud), X_moved);
    next.timings.push_back({spec_.source.id, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count()});
    frame = std::move(next);
    process_view(frame, debug_dir);
  }
}

void Pipeline::process_view(Frame& frame, const std::string& debug_dir) {
  bool in_fallback = false;
  for (size_t i = 0; i < stages_.size(); ++i) {
    const auto& st = spec_.stages[i];
    if (!st.fallback_for.empty() && !in_fallback) continue;  // only when its target gave nothing
    if (!st.fallback_for.empty() && in_fallback && frame.fallback_stage != st.id) continue;
    StageContext ctx(frame, st.binding, debug_dir);
    auto t0 = std::chrono::steady_clock::now();
    try {
      stages_[i]->process(ctx);
    } catch (const std::exception& e) {
      throw StageError("stage '" + st.id + "' (" + st.plugin + ") failed on frame '" + frame.name + "': " + e.what());
    }
    double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    frame.timings.push_back({st.id, ms});
    if (!frame.ended) continue;
    if (in_fallback) {  // the fallback found nothing either: say what ended the frame before it
      frame.reason += " (before the fallback, " + frame.fallback_after + ": " + frame.fallback_reason + ")";
      return;
    }
    // A fallback stands in when its target, or a stage before it, found nothing to grasp; not
    // when the stage that ended the frame feeds the fallback (a segmenter that saw an empty bin).
    if (frame.status != "nothing_to_grasp") return;
    std::size_t jump = stages_.size();
    for (std::size_t j = i + 1; j < stages_.size() && jump == stages_.size(); ++j) {
      const auto& f = spec_.stages[j];
      if (f.fallback_for.empty()) continue;
      bool feeds = false;
      for (const auto& [port, in] : f.binding.inputs) feeds |= in.key.rfind(st.id + ".", 0) == 0;
      if (feeds) break;
      for (std::size_t t = i; t < j; ++t)
        if (spec_.stages[t].id == f.fallback_for) jump = j;
    }
    if (jump == stages_.size()) return;
    frame.fallback_stage = spec_.stages[jump].id;
    frame.fallback_after = frame.ended_by;
    frame.fallback_reason = frame.reason;
    frame.ended = false;
    frame.status = "ok";
    frame.reason.clear();
    frame.ended_by.clear();
    in_fallback = true;
    i = jump - 1;
  }
  if (!spec_.grasp_key.empty() && !frame.has(spec_.grasp_key)) {
    frame.status = "nothing_to_grasp";
    if (frame.reason.empty()) frame.reason = "no stage produced a grasp";
  }
}

}  // namespace crease
