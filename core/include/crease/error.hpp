#pragma once
// Every failure in crease is an exception with a message that says what, where and why.
#include <stdexcept>
#include <string>
#include <vector>

namespace crease {

/// Base of all crease errors.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  ~Error() override;
};

/// One problem found in a configuration file, with its position.
struct Diagnostic {
  std::string file;
  int line = 0;    // 1-based; 0 = unknown
  int column = 0;  // 1-based
  std::string stage_id;
  std::string plugin;
  std::string key;
  std::string message;
  std::string str() const;  // "file:line:column: stage 'id' (plugin): key 'x': message"
};

/// A configuration (descriptor, parameter) problem; carries every problem found, not just one.
class ConfigError : public Error {
 public:
  explicit ConfigError(std::vector<Diagnostic> diagnostics);
  ~ConfigError() override;
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

/// A plugin library could not be found, opened, or does not carry a valid entry point.
class PluginLoadError : public Error {
 public:
  using Error::Error;
  ~PluginLoadError() override;
};

/// A plugin name that no manifest declares.
class UnknownPluginError : public Error {
 public:
  UnknownPluginError(const std::string& name, const std::vector<std::string>& known);
  ~UnknownPluginError() override;
};

/// Input data (a point cloud file, a frame) that cannot be used.
class InputError : public Error {
 public:
  using Error::Error;
  ~InputError() override;
};

/// A stage failed while processing a frame.
class StageError : public Error {
 public:
  using Error::Error;
  ~StageError() override;
};

/// A source could not produce the scene asked of it (a simulated cloth that never settled in
/// place after every drop). Benchmark suites and the task loop exclude the seed and count it;
/// any other error (a missing robot description, a broken descriptor) stops them.
class SceneUnavailableError : public Error {
 public:
  using Error::Error;
  ~SceneUnavailableError() override;
};

/// The closest name (Levenshtein distance) among `known`, or "" when nothing is close.
std::string nearest_name(const std::string& name, const std::vector<std::string>& known);

}  // namespace crease
