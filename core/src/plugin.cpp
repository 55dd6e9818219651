#include <crease/plugin.hpp>

namespace crease {

Stage::~Stage() = default;
Source::~Source() = default;

const char* core_abi_tag() { return CREASE_ABI_TAG; }

const char* plugin_kind_name(PluginKind k) {
  switch (k) {
    case PluginKind::source: return "source";
    case PluginKind::segmenter: return "segmenter";
    case PluginKind::cue: return "cue";
    case PluginKind::path: return "path";
    case PluginKind::pose: return "pose";
    case PluginKind::selector: return "selector";
    case PluginKind::planner: return "planner";
    case PluginKind::robot: return "robot";
    case PluginKind::judge: return "judge";
    case PluginKind::stage: return "stage";
    case PluginKind::sensor: return "sensor";
  }
  return "?";
}

PluginKind plugin_kind_from_name(const std::string& name) {
  for (int i = 0; i <= static_cast<int>(PluginKind::sensor); ++i) {
    auto k = static_cast<PluginKind>(i);
    std::string n = plugin_kind_name(k);
    if (name == n || name == n + "s") return k;
  }
  throw Error("unknown plugin kind '" + name +
              "' (known: source, segmenter, cue, path, pose, selector, planner, robot, judge, stage, sensor)");
}

}  // namespace crease
