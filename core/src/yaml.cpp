#include <crease/yaml.hpp>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace crease::yaml {

bool parse_real(const std::string& s, double& out) {
  if (s.empty() || std::isspace(static_cast<unsigned char>(s.front()))) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno == 0 && std::isfinite(out);
}

bool parse_integer(const std::string& s, long long& out) {
  if (s.empty() || std::isspace(static_cast<unsigned char>(s.front()))) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtoll(s.c_str(), &end, 10);
  return end == s.c_str() + s.size() && errno == 0;
}

bool parse_bool(const std::string& s, bool& out) {
  if (s == "true") return out = true, true;
  if (s == "false") return out = false, true;
  return false;
}

YAML::Node Checker::load(const std::string& path, const std::string& from_file, const YAML::Mark& from) {
  auto cannot = [&](const std::string& why) {
    if (from_file.empty()) add_at(path, YAML::Mark::null_mark(), "", "cannot read the file: " + why);
    else add_at(from_file, from, "include", "cannot read included file " + path + ": " + why);
  };
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (ec || !fs::exists(st)) {
    cannot("no such file");
    return {};
  }
  if (fs::is_directory(st)) {
    cannot("it is a directory");
    return {};
  }
  const auto size = fs::file_size(path, ec);
  if (!ec && size > kMaxFileBytes) {
    cannot("it is " + std::to_string(size) + " bytes, more than a configuration file may be (" + std::to_string(kMaxFileBytes) + ")");
    return {};
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) {
    cannot("a read error");
    return {};
  }
  try {
    return YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    add_at(path, e.mark, "", "YAML syntax error: " + e.msg);
    return {};
  }
}

void Checker::add_at(const std::string& file, const YAML::Mark& at, const std::string& key, const std::string& message) {
  Diagnostic d;
  d.file = file;
  if (!at.is_null()) {
    d.line = at.line + 1;
    d.column = at.column + 1;
  }
  d.key = key;
  d.message = message;
  diags_.push_back(d);
}

void Checker::add(const YAML::Node& at, const std::string& key, const std::string& message) {
  add_at(file_, at ? at.Mark() : YAML::Mark::null_mark(), key, message);
}

std::optional<std::string> Checker::key_text(const YAML::Node& key) {
  if (!key.IsScalar()) {
    add(key, "", std::string("a key must be a plain name, not a ") + (key.IsMap() ? "map" : key.IsSequence() ? "list" : "null"));
    return std::nullopt;
  }
  return key.Scalar();
}

bool Checker::keys(const YAML::Node& map, const std::set<std::string>& allowed, const std::set<std::string>& required,
                   const std::string& what) {
  if (!map.IsMap()) {
    add(map, "", what + " must be a map");
    return false;
  }
  bool ok = true;
  for (auto it = map.begin(); it != map.end(); ++it) {
    auto k = key_text(it->first);
    if (!k) {
      ok = false;
      continue;
    }
    if (!allowed.count(*k)) {
      std::string known;
      for (const auto& a : allowed) known += (known.empty() ? "" : ", ") + a;
      add(it->first, *k, "unknown key in " + what + " (allowed: " + known + ")");
      ok = false;
    }
  }
  for (const auto& r : required)
    if (!map[r]) {
      add(map, r, "missing required key in " + what);
      ok = false;
    }
  return ok;
}

std::optional<std::string> Checker::scalar(const YAML::Node& map, const std::string& key, bool required, const char* expected) {
  if (!map.IsMap()) return std::nullopt;
  const YAML::Node n = map[key];
  if (!n) {
    if (required) add(map, key, "missing required key");
    return std::nullopt;
  }
  if (!n.IsScalar()) {
    add(n, key, std::string("expected ") + expected + ", got " + (n.IsMap() ? "a map" : n.IsSequence() ? "a list" : "nothing (null)"));
    return std::nullopt;
  }
  return n.Scalar();
}

std::optional<std::string> Checker::text(const YAML::Node& map, const std::string& key, bool required) {
  return scalar(map, key, required, "a string");
}

std::optional<double> Checker::real(const YAML::Node& map, const std::string& key, bool required) {
  auto s = scalar(map, key, required, "a real number");
  double v;
  if (!s) return std::nullopt;
  if (!parse_real(*s, v)) {
    add(map[key], key, "expected a finite real number, got '" + *s + "'");
    return std::nullopt;
  }
  return v;
}

std::optional<long long> Checker::integer(const YAML::Node& map, const std::string& key, bool required) {
  auto s = scalar(map, key, required, "an integer");
  long long v;
  if (!s) return std::nullopt;
  if (!parse_integer(*s, v)) {
    add(map[key], key, "expected an integer (64-bit), got '" + *s + "'");
    return std::nullopt;
  }
  return v;
}

std::optional<bool> Checker::boolean(const YAML::Node& map, const std::string& key, bool required) {
  auto s = scalar(map, key, required, "a bool");
  bool v;
  if (!s) return std::nullopt;
  if (!parse_bool(*s, v)) {
    add(map[key], key, "expected a bool (true/false), got '" + *s + "'");
    return std::nullopt;
  }
  return v;
}

std::optional<std::vector<double>> Checker::reals(const YAML::Node& map, const std::string& key, std::size_t size, bool required) {
  if (!map.IsMap()) return std::nullopt;
  const YAML::Node n = map[key];
  if (!n) {
    if (required) add(map, key, "missing required key");
    return std::nullopt;
  }
  if (!n.IsSequence() || (size > 0 && n.size() != size)) {
    add(n, key, size > 0 ? "expected a list of " + std::to_string(size) + " real numbers" : "expected a list of real numbers");
    return std::nullopt;
  }
  std::vector<double> v;
  for (const auto& e : n) {
    double d;
    if (!e.IsScalar() || !parse_real(e.Scalar(), d)) {
      add(e, key, "expected a finite real number" + (e.IsScalar() ? ", got '" + e.Scalar() + "'" : std::string()));
      return std::nullopt;
    }
    v.push_back(d);
  }
  return v;
}

void Checker::throw_if_any() const {
  if (!diags_.empty()) throw ConfigError(diags_);
}

}  // namespace crease::yaml
