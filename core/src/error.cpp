#include <crease/error.hpp>

#include <algorithm>
#include <sstream>

namespace crease {

Error::~Error() = default;
PluginLoadError::~PluginLoadError() = default;
InputError::~InputError() = default;
StageError::~StageError() = default;
SceneUnavailableError::~SceneUnavailableError() = default;

std::string Diagnostic::str() const {
  std::ostringstream s;
  s << (file.empty() ? "<descriptor>" : file);
  if (line > 0) s << ':' << line << ':' << column;
  s << ':';
  if (!stage_id.empty() || !plugin.empty()) {
    s << " stage '" << stage_id << "'";
    if (!plugin.empty()) s << " (" << plugin << ")";
    s << ':';
  }
  if (!key.empty()) s << " key '" << key << "':";
  s << ' ' << message;
  return s.str();
}

namespace {
std::string join_diagnostics(const std::vector<Diagnostic>& ds) {
  std::ostringstream s;
  bool one_file = !ds.empty();
  for (const auto& d : ds) one_file = one_file && d.file == ds.front().file && !d.file.empty();
  s << ds.size() << (ds.size() == 1 ? " problem" : " problems") << " in " << (one_file ? ds.front().file : std::string("the configuration")) << ":";
  for (const auto& d : ds) s << "\n  " << d.str();
  return s.str();
}
std::string unknown_plugin_message(const std::string& name, const std::vector<std::string>& known) {
  std::ostringstream s;
  s << "unknown plugin '" << name << "'";
  std::string near = nearest_name(name, known);
  if (!near.empty()) s << " (did you mean '" << near << "'?)";
  s << "; known plugins are:";
  for (size_t i = 0; i < known.size(); ++i) s << (i ? ", " : " ") << known[i];
  if (known.empty()) s << " none (is CREASE_PLUGIN_PATH set?)";
  return s.str();
}
}  // namespace

ConfigError::ConfigError(std::vector<Diagnostic> diagnostics)
    : Error(join_diagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}
ConfigError::~ConfigError() = default;

UnknownPluginError::UnknownPluginError(const std::string& name, const std::vector<std::string>& known)
    : Error(unknown_plugin_message(name, known)) {}
UnknownPluginError::~UnknownPluginError() = default;

std::string nearest_name(const std::string& name, const std::vector<std::string>& known) {
  // Levenshtein distance; small lists, so the plain O(nm) table is fine.
  auto distance = [](const std::string& a, const std::string& b) {
    std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
      cur[0] = i;
      for (size_t j = 1; j <= b.size(); ++j)
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
      std::swap(prev, cur);
    }
    return prev[b.size()];
  };
  std::string best;
  size_t best_d = std::max<size_t>(2, name.size() / 3) + 1;
  for (const auto& k : known) {
    size_t d = distance(name, k);
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  return best;
}

}  // namespace crease
