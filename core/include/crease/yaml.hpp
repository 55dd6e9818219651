#pragma once
// Strict YAML for every crease configuration file (pipeline descriptors, robot descriptions,
// controllers, suites): a file that cannot be read, a syntax error, a value of the wrong type,
// an unknown or a missing key each become a Diagnostic with file:line:column and key, and all of
// them are thrown together as one ConfigError. yaml-cpp's own exceptions (bad conversion,
// invalid node) never leave these helpers. Needs yaml-cpp (a private dependency of crease::core
// that out-of-tree code using this header must link itself).
#include <crease/error.hpp>

#include <optional>
#include <set>
#include <string>
#include <vector>
#include <yaml-cpp/yaml.h>

namespace crease::yaml {

/// Files larger than this are refused before parsing (no configuration is near it).
constexpr std::uintmax_t kMaxFileBytes = 4u << 20;

/// Collects the problems of one or more files; throw_if_any() throws them as one ConfigError.
class Checker {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}
  /// Loads `path`: not found, a directory, too large, unreadable or a syntax error are
  /// recorded (the result is then a null node). With `from_file`, a file that cannot be read is
  /// reported where it is named (an include line), a syntax error still in `path` itself.
  YAML::Node load(const std::string& path, const std::string& from_file = "", const YAML::Mark& from = YAML::Mark::null_mark());
  const std::string& file() const { return file_; }
  void set_file(std::string f) { file_ = std::move(f); }

  void add(const YAML::Node& at, const std::string& key, const std::string& message);
  void add_at(const std::string& file, const YAML::Mark& at, const std::string& key, const std::string& message);
  /// Allowed and required keys of a map (also reports a node that is not a map).
  bool keys(const YAML::Node& map, const std::set<std::string>& allowed, const std::set<std::string>& required,
            const std::string& what);

  /// Typed values of `map[key]`; a missing key gives nullopt without a report unless `required`.
  std::optional<std::string> text(const YAML::Node& map, const std::string& key, bool required = true);
  std::optional<double> real(const YAML::Node& map, const std::string& key, bool required = true);
  std::optional<long long> integer(const YAML::Node& map, const std::string& key, bool required = true);
  std::optional<bool> boolean(const YAML::Node& map, const std::string& key, bool required = true);
  std::optional<std::vector<double>> reals(const YAML::Node& map, const std::string& key, std::size_t size, bool required = true);
  /// A map key as text (a key that is itself a map or a list is reported).
  std::optional<std::string> key_text(const YAML::Node& key);

  bool ok() const { return diags_.empty(); }
  const std::vector<Diagnostic>& diagnostics() const { return diags_; }
  std::vector<Diagnostic>& diagnostics() { return diags_; }
  void throw_if_any() const;

  /// Runs `body`; a yaml-cpp exception that escapes it becomes a diagnostic of this file.
  template <typename F>
  void guard(F&& body) {
    try {
      body();
    } catch (const YAML::Exception& e) {
      add_at(file_, e.mark, "", "invalid YAML value: " + e.msg);
    }
  }

 private:
  std::optional<std::string> scalar(const YAML::Node& map, const std::string& key, bool required, const char* expected);
  std::string file_;
  std::vector<Diagnostic> diags_;
};

/// The strict scalar parsers the Checker uses: whole string, finite for reals, no overflow.
bool parse_real(const std::string& s, double& out);
bool parse_integer(const std::string& s, long long& out);
bool parse_bool(const std::string& s, bool& out);

}  // namespace crease::yaml
