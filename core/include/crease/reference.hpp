#pragma once
// Human-readable descriptions of plugins, for `crease describe` and the generated reference.
#include <crease/plugin.hpp>
#include <string>
#include <vector>

namespace crease {
std::string describe_plugin(const PluginInfo& info);
/// docs/reference/plugins.md, from the plugins' declarations (sorted by kind, then name).
std::string reference_markdown(const std::vector<PluginInfo>& infos);
}  // namespace crease
