#pragma once
// Typed, documented plugin parameters: declared up front with a default (or none = required),
// unit, valid range and doc; checked against the descriptor before the first frame.
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace crease {

enum class ParamType { boolean, integer, real, text, real_list };
const char* param_type_name(ParamType t);

using ParamValue = std::variant<bool, long long, double, std::string, std::vector<double>>;
std::string param_value_str(const ParamValue& v);

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::real;
  std::optional<ParamValue> default_value;  // nullopt: the descriptor must set it
  std::string unit;                         // "m", "rad", "" ...
  std::optional<double> min;                // inclusive; for lists, per element
  std::optional<double> max;
  std::vector<std::string> choices;         // text only; empty = any
  std::string doc;
};

// Short builders for the declarations in plugins' info().
ParamSpec param_real(std::string name, double def, std::string unit, std::optional<double> min,
                     std::optional<double> max, std::string doc);
ParamSpec param_int(std::string name, long long def, std::optional<double> min,
                    std::optional<double> max, std::string doc);
ParamSpec param_bool(std::string name, bool def, std::string doc);
ParamSpec param_text(std::string name, std::optional<std::string> def,
                     std::vector<std::string> choices, std::string doc);
ParamSpec param_real_list(std::string name, std::vector<double> def, std::string unit,
                          std::optional<double> min, std::optional<double> max, std::string doc);

/// The checked values of one stage's parameters (every declared name present).
class ParamValues {
 public:
  void set(const std::string& name, ParamValue v) { values_[name] = std::move(v); }
  bool has(const std::string& name) const { return values_.count(name) != 0; }
  double real(const std::string& name) const;
  long long integer(const std::string& name) const;
  bool boolean(const std::string& name) const;
  const std::string& text(const std::string& name) const;
  const std::vector<double>& real_list(const std::string& name) const;
  const std::map<std::string, ParamValue>& all() const { return values_; }
  /// The defaults of `specs` (for tests and programmatic use); throws if one has no default.
  static ParamValues defaults(const std::vector<ParamSpec>& specs);

 private:
  const ParamValue& get(const std::string& name) const;
  std::map<std::string, ParamValue> values_;
};

/// Checks a value against its spec; returns "" when fine, else what is wrong.
std::string check_param_value(const ParamSpec& spec, const ParamValue& v);

}  // namespace crease
