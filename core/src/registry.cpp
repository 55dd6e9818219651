#include <crease/registry.hpp>

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>
#include <cstdlib>
#include <dlfcn.h>
#include <filesystem>
#include <sstream>
#include <yaml-cpp/yaml.h>

namespace fs = std::filesystem;

namespace crease {

std::vector<std::string> Registry::default_search_path() {
  std::vector<std::string> path;
  if (const char* env = std::getenv("CREASE_PLUGIN_PATH")) {
    std::stringstream ss(env);
    std::string item;
    while (std::getline(ss, item, ':'))
      if (!item.empty()) path.push_back(item);
  }
  boost::system::error_code ec;
  auto exe = boost::dll::program_location(ec);
  if (!ec) path.push_back((fs::path(exe.string()).parent_path().parent_path() / "lib" / "crease" / "plugins").string());
  path.push_back(CREASE_INSTALL_PLUGIN_DIR);
  std::vector<std::string> unique;
  for (auto& p : path) {
    std::error_code e;
    auto canon = fs::weakly_canonical(p, e).string();
    if (e) canon = p;
    if (std::find(unique.begin(), unique.end(), canon) == unique.end()) unique.push_back(canon);
  }
  return unique;
}

Registry& Registry::instance() {
  // Never destroyed: the libraries it holds must outlive every object they made.
  static Registry* r = new Registry(default_search_path());
  return *r;
}

Registry::Registry(std::vector<std::string> search_path) : search_path_(std::move(search_path)) { scan(); }

void Registry::scan() {
  for (const auto& dir : search_path_) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.path().filename().string().size() > 12 &&
          e.path().filename().string().rfind(".plugin.yaml") == e.path().filename().string().size() - 12)
        files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      YAML::Node doc;
      try {
        doc = YAML::LoadFile(f.string());
      } catch (const YAML::Exception& e) {
        throw PluginLoadError("bad plugin manifest " + f.string() + ": " + e.what());
      }
      PluginManifest m;
      m.manifest_path = f.string();
      try {
        for (const char* key : {"name", "kind", "library"})
          if (!doc[key]) throw PluginLoadError("bad plugin manifest " + f.string() + ": missing key '" + key + "'");
        m.name = doc["name"].as<std::string>();
        m.kind = plugin_kind_from_name(doc["kind"].as<std::string>());
        m.library_path = (f.parent_path() / doc["library"].as<std::string>()).string();
      } catch (const YAML::Exception& e) {
        throw PluginLoadError("bad plugin manifest " + f.string() + ": " + e.what());
      } catch (const PluginLoadError&) {
        throw;
      } catch (const Error& e) {
        throw PluginLoadError("bad plugin manifest " + f.string() + ": " + e.what());
      }
      manifests_.emplace(m.name, m);  // the first on the search path wins
    }
  }
}

std::vector<std::string> Registry::names() const {
  std::vector<std::string> n;
  for (const auto& [name, m] : manifests_) n.push_back(name);
  return n;
}

const PluginManifest& Registry::manifest(const std::string& name) const {
  auto it = manifests_.find(name);
  if (it == manifests_.end()) throw UnknownPluginError(name, names());
  return it->second;
}

LoadedPlugin Registry::load_library(const std::string& path) {
  namespace dll = boost::dll;
  if (!fs::exists(path)) throw PluginLoadError("cannot load plugin library " + path + ": no such file");
  auto lib = std::make_shared<dll::shared_library>();
  boost::system::error_code ec;
  // rtld_now: undefined symbols surface here, at load, with the dynamic loader's own message.
  lib->load(dll::fs::path(path), dll::load_mode::rtld_now | dll::load_mode::rtld_local, ec);
  if (ec) {
    // Boost.DLL reports a generic error code; ask the dynamic loader once more for its own text
    // (an undefined symbol, a missing dependency), which is the real cause.
    std::string why = ec.message();
    if (void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL)) dlclose(h);
    else if (const char* e = dlerror()) why = e;
    throw PluginLoadError("cannot load plugin library " + path + ": " + why);
  }
  if (!lib->has("crease_plugin_entry"))
    throw PluginLoadError("plugin library " + path +
                          " has no crease_plugin_entry symbol: it was not built with CREASE_PLUGIN(Class)");
  using EntryFn = const PluginEntry*();
  const PluginEntry* entry = nullptr;
  try {
    entry = lib->get_alias<EntryFn>("crease_plugin_entry")();
  } catch (const std::exception& e) {
    throw PluginLoadError("plugin library " + path + ": cannot read its entry point: " + e.what());
  }
  if (!entry || !entry->abi_tag)
    throw PluginLoadError("plugin library " + path + ": its entry point returned no table");
  if (std::string(entry->abi_tag) != core_abi_tag())
    throw PluginLoadError("plugin library " + path + " was built for ABI '" + entry->abi_tag +
                          "' but this crease is '" + core_abi_tag() +
                          "': rebuild the plugin against this crease with the same compiler and flags");
  LoadedPlugin p;
  p.entry = entry;
  p.library = lib;
  try {
    p.info = entry->info();
  } catch (const std::exception& e) {
    throw PluginLoadError("plugin library " + path + ": its info() threw: " + e.what());
  }
  p.manifest.name = p.info.name;
  p.manifest.kind = p.info.kind;
  p.manifest.library_path = path;
  bool is_source = p.info.kind == PluginKind::source;
  if ((is_source && !entry->create_source) || (!is_source && !entry->create_stage))
    throw PluginLoadError("plugin library " + path + ": plugin '" + p.info.name + "' declares kind " +
                          plugin_kind_name(p.info.kind) + " but its class is not a " +
                          (is_source ? "crease::Source" : "crease::Stage"));
  return p;
}

const LoadedPlugin& Registry::load(const std::string& name) {
  auto it = loaded_.find(name);
  if (it != loaded_.end()) return it->second;
  const PluginManifest& m = manifest(name);
  LoadedPlugin p = load_library(m.library_path);
  if (p.info.name != m.name || p.info.kind != m.kind)
    throw PluginLoadError("plugin library " + m.library_path + " declares '" + p.info.name + "' (" +
                          plugin_kind_name(p.info.kind) + ") but its manifest " + m.manifest_path +
                          " says '" + m.name + "' (" + plugin_kind_name(m.kind) + ")");
  p.manifest = m;
  return loaded_.emplace(name, std::move(p)).first->second;
}

std::shared_ptr<Stage> LoadedPlugin::create_stage() const {
  if (!entry->create_stage) throw Error("plugin '" + info.name + "' is not a stage");
  auto lib = library;  // the deleter keeps the library alive while the object lives
  return std::shared_ptr<Stage>(entry->create_stage().release(), [lib](Stage* s) { delete s; });
}

std::shared_ptr<Source> LoadedPlugin::create_source() const {
  if (!entry->create_source) throw Error("plugin '" + info.name + "' is not a source");
  auto lib = library;
  return std::shared_ptr<Source>(entry->create_source().release(), [lib](Source* s) { delete s; });
}

}  // namespace crease
