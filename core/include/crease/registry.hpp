#pragma once
// Finds plugins by name through their manifests and loads their libraries with Boost.DLL.
// Libraries stay loaded for the life of the process (objects made by a plugin, their deleters
// and their exceptions must never outlive the code that made them).
#include <crease/plugin.hpp>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace boost { namespace dll { class shared_library; } }

namespace crease {

struct PluginManifest {
  std::string name;
  PluginKind kind = PluginKind::stage;
  std::string library_path;  // absolute
  std::string manifest_path;
};

/// A loaded plugin: its self-description and factories. Holds its library alive.
struct LoadedPlugin {
  PluginManifest manifest;
  PluginInfo info;
  const PluginEntry* entry = nullptr;
  std::shared_ptr<boost::dll::shared_library> library;
  std::shared_ptr<Stage> create_stage() const;
  std::shared_ptr<Source> create_source() const;
  std::shared_ptr<Robot> create_robot() const;
};

class Registry {
 public:
  /// Search path: $CREASE_PLUGIN_PATH (':'-separated), then <exe>/../lib/crease/plugins, or
  /// when that does not exist the install prefix's plugin dir.
  static std::vector<std::string> default_search_path();
  /// The process-wide registry over the default search path.
  static Registry& instance();

  explicit Registry(std::vector<std::string> search_path);
  const std::vector<std::string>& search_path() const { return search_path_; }
  /// Sorted names of all plugins found in manifests.
  std::vector<std::string> names() const;
  /// Sorted names of the plugins of one kind (as their manifests declare it).
  std::vector<std::string> names(PluginKind kind) const;
  bool has(const std::string& name) const { return manifests_.count(name) != 0; }
  const PluginManifest& manifest(const std::string& name) const;  // throws UnknownPluginError
  /// Loads (once) and returns the plugin; throws UnknownPluginError / PluginLoadError.
  const LoadedPlugin& load(const std::string& name);
  /// Loads a library by path directly (tests, out-of-tree development).
  static LoadedPlugin load_library(const std::string& path);
  /// Manifests that could not be used, each with the reason: unreadable or malformed ones
  /// (skipped; the other plugins still load) and names declared twice (an error when loaded).
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  void scan();
  std::vector<std::string> search_path_;
  std::map<std::string, PluginManifest> manifests_;
  std::map<std::string, LoadedPlugin> loaded_;
  std::map<std::string, std::string> duplicates_;  // name -> why it cannot be loaded
  std::vector<std::string> problems_;
};

}  // namespace crease
