#include <crease/registry.hpp>

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>
#include <cstdlib>
#include <crease/yaml.hpp>
#include <cstring>
#include <dlfcn.h>
#include <elf.h>
#include <fstream>
#include <limits>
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
  // Next to the executable (a build tree, or an installed crease: the same place as the
  // install prefix then). The install prefix is searched only when that does not exist, so a
  // build tree and an installed crease never both declare every plugin.
  std::error_code exists_ec;
  const fs::path beside = ec ? fs::path() : fs::path(exe.string()).parent_path().parent_path() / "lib" / "crease" / "plugins";
  if (!beside.empty() && fs::is_directory(beside, exists_ec)) path.push_back(beside.string());
  else path.push_back(CREASE_INSTALL_PLUGIN_DIR);
  std::vector<std::string> unique;
  for (auto& p : path) {
    std::error_code e;
    auto canon = fs::weakly_canonical(p, e).string();
    if (e) canon = p;
    if (std::find(unique.begin(), unique.end(), canon) == unique.end()) unique.push_back(canon);
  }
  return unique;
}

namespace {
// "" when `path` is an ELF shared object whose segments and section table lie inside the file.
std::string check_elf(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (!f || ec) return "cannot open it";
  Elf64_Ehdr eh{};
  if (size < sizeof eh || !f.read(reinterpret_cast<char*>(&eh), sizeof eh)) return "not an ELF library (too short)";
  if (std::memcmp(eh.e_ident, ELFMAG, SELFMAG) != 0) return "not an ELF library";
  if (eh.e_ident[EI_CLASS] != ELFCLASS64) return "not a 64-bit ELF library";
  if (eh.e_type != ET_DYN) return "not a shared library (ELF type " + std::to_string(eh.e_type) + ")";
  const auto end_of = [&](std::uint64_t off, std::uint64_t n, std::uint64_t each) {
    return each != 0 && n <= (std::numeric_limits<std::uint64_t>::max() - off) / each ? off + n * each : std::numeric_limits<std::uint64_t>::max();
  };
  if (end_of(eh.e_phoff, eh.e_phnum, eh.e_phentsize) > size || eh.e_phentsize != sizeof(Elf64_Phdr))
    return "truncated or damaged: its program headers lie past the end of the file (" + std::to_string(size) + " bytes)";
  if (eh.e_shnum > 0 && end_of(eh.e_shoff, eh.e_shnum, eh.e_shentsize) > size)
    return "truncated: its section table lies past the end of the file (" + std::to_string(size) + " bytes)";
  for (unsigned k = 0; k < eh.e_phnum; ++k) {
    Elf64_Phdr ph{};
    f.seekg(static_cast<std::streamoff>(eh.e_phoff + k * sizeof ph));
    if (!f.read(reinterpret_cast<char*>(&ph), sizeof ph)) return "cannot read its program headers";
    if (ph.p_type == PT_LOAD && (ph.p_offset > size || ph.p_filesz > size - ph.p_offset))
      return "truncated: a loadable segment ends at byte " + std::to_string(ph.p_offset + ph.p_filesz) + " of a " + std::to_string(size) +
             "-byte file";
  }
  return "";
}
}  // namespace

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
      // One bad manifest is reported and skipped; the others still load.
      PluginManifest m;
      m.manifest_path = f.string();
      try {
        yaml::Checker check(f.string());
        const YAML::Node doc = check.load(f.string());
        if (check.ok() && check.keys(doc, {"name", "kind", "library"}, {"name", "kind", "library"}, "a plugin manifest")) {
          m.name = check.text(doc, "name").value_or("");
          const auto kind = check.text(doc, "kind");
          const auto library = check.text(doc, "library");
          if (kind) m.kind = plugin_kind_from_name(*kind);
          if (library) m.library_path = (f.parent_path() / *library).string();
        }
        check.throw_if_any();
        if (m.name.empty()) throw Error("the plugin name is empty");
      } catch (const ConfigError& e) {
        std::string why;
        for (const auto& d : e.diagnostics()) why += (why.empty() ? "" : "; ") + d.str();
        problems_.push_back("skipped plugin manifest " + f.string() + ": " + why);
        continue;
      } catch (const Error& e) {
        problems_.push_back("skipped plugin manifest " + f.string() + ": " + e.what());
        continue;
      }
      auto [it, inserted] = manifests_.emplace(m.name, m);
      if (!inserted) {
        // Names are global (descriptors use them): two plugins of one name is an error, never
        // a silent shadowing.
        const std::string why = "plugin '" + m.name + "' is declared twice: by " + it->second.manifest_path + " (library " +
                                it->second.library_path + ") and by " + m.manifest_path + " (library " + m.library_path +
                                "); rename one of them";
        if (!duplicates_.count(m.name)) problems_.push_back(why);
        duplicates_[m.name] = why;
      }
    }
  }
}

std::vector<std::string> Registry::names() const {
  std::vector<std::string> n;
  for (const auto& [name, m] : manifests_) n.push_back(name);
  return n;
}

std::vector<std::string> Registry::names(PluginKind kind) const {
  std::vector<std::string> n;
  for (const auto& [name, m] : manifests_)
    if (m.kind == kind) n.push_back(name);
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
  // dlopen maps the file's segments as its headers say: a truncated library would be mapped
  // past its end and the first touch of a missing page kills the process with SIGBUS.
  if (std::string why = check_elf(path); !why.empty()) throw PluginLoadError("cannot load plugin library " + path + ": " + why);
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
  // Declared defaults must satisfy their own declared ranges and choices (checked once, here,
  // so a plugin's bad default is its author's error at load, not a user's at run time).
  for (const auto& spec : p.info.params)
    if (spec.default_value)
      if (std::string why = check_param_value(spec, *spec.default_value); !why.empty())
        throw PluginLoadError("plugin library " + path + ": plugin '" + p.info.name + "' declares parameter '" + spec.name +
                              "' with a default outside its own declaration: " + why);
  p.manifest.name = p.info.name;
  p.manifest.kind = p.info.kind;
  p.manifest.library_path = path;
  // The kind decides the factory: sources and sensors make a Source, robots a Robot, the rest a Stage.
  const bool is_source = p.info.kind == PluginKind::source || p.info.kind == PluginKind::sensor;
  const bool is_robot = p.info.kind == PluginKind::robot;
  const bool ok = is_source ? entry->create_source != nullptr : is_robot ? entry->create_robot != nullptr : entry->create_stage != nullptr;
  if (!ok)
    throw PluginLoadError("plugin library " + path + ": plugin '" + p.info.name + "' declares kind " +
                          plugin_kind_name(p.info.kind) + " but its class is not a " +
                          (is_source ? "crease::Source" : is_robot ? "crease::Robot" : "crease::Stage"));
  return p;
}

const LoadedPlugin& Registry::load(const std::string& name) {
  auto it = loaded_.find(name);
  if (it != loaded_.end()) return it->second;
  const PluginManifest& m = manifest(name);
  if (auto d = duplicates_.find(name); d != duplicates_.end()) throw PluginLoadError(d->second);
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

std::shared_ptr<Robot> LoadedPlugin::create_robot() const {
  if (!entry->create_robot) throw Error("plugin '" + info.name + "' is not a robot");
  auto lib = library;
  return std::shared_ptr<Robot>(entry->create_robot().release(), [lib](Robot* r) { delete r; });
}

std::shared_ptr<Source> LoadedPlugin::create_source() const {
  if (!entry->create_source) throw Error("plugin '" + info.name + "' is not a source");
  auto lib = library;
  return std::shared_ptr<Source>(entry->create_source().release(), [lib](Source* s) { delete s; });
}

}  // namespace crease
