#pragma once
// Typed parameter structs, declared once (Drake's `Serialize(Archive*)` + DRAKE_NVP pattern).
// A plugin's parameters are a struct: its member initialisers are the defaults, and one
// `describe` template names each field with its unit, range and doc. From that one declaration
// come both the ParamSpecs of info() (checked against the descriptor before the first frame; the
// registry checks each default against its own range when the plugin registers) and the typed
// values in configure(). A parameter's name is written once; reading it is reading a field.
//
//   struct Params {
//     double pregrasp_distance = 0.10;
//     template <class A> void describe(A& a) {
//       a.real("pregrasp_distance", pregrasp_distance, "m", 0.0, 0.5, "pre-grasp stand-off");
//     }
//   };
//   info():      param_specs<Params>()
//   configure(): params_ = read_params<Params>(values);
#include <crease/error.hpp>
#include <crease/params.hpp>

#include <optional>
#include <string>
#include <vector>

namespace crease {
namespace detail {

// Collects the declarations, with the struct's initial values as the defaults.
class SpecArchive {
 public:
  void real(const char* name, double& v, std::string unit, std::optional<double> min, std::optional<double> max, std::string doc) {
    add(param_real(name, v, std::move(unit), min, max, std::move(doc)));
  }
  template <class Int>
  void integer(const char* name, Int& v, std::optional<double> min, std::optional<double> max, std::string doc) {
    add(param_int(name, static_cast<long long>(v), min, max, std::move(doc)));
  }
  void boolean(const char* name, bool& v, std::string doc) { add(param_bool(name, v, std::move(doc))); }
  void text(const char* name, std::string& v, std::vector<std::string> choices, std::string doc) {
    add(param_text(name, v, std::move(choices), std::move(doc)));
  }
  /// A text the descriptor must set (no default).
  void required_text(const char* name, std::string&, std::vector<std::string> choices, std::string doc) {
    add(param_text(name, std::nullopt, std::move(choices), std::move(doc)));
  }
  void real_list(const char* name, std::vector<double>& v, std::string unit, std::optional<double> min, std::optional<double> max,
                 std::string doc) {
    add(param_real_list(name, v, std::move(unit), min, max, std::move(doc)));
  }
  std::vector<ParamSpec> specs;

 private:
  void add(ParamSpec s) {
    for (const auto& e : specs)
      if (e.name == s.name) throw Error("parameter '" + s.name + "' is declared twice in one parameter struct");
    specs.push_back(std::move(s));
  }
};

// Fills the fields from checked values.
class ReadArchive {
 public:
  explicit ReadArchive(const ParamValues& p) : p_(p) {}
  void real(const char* name, double& v, const std::string&, std::optional<double>, std::optional<double>, const std::string&) {
    v = p_.real(name);
  }
  template <class Int>
  void integer(const char* name, Int& v, std::optional<double>, std::optional<double>, const std::string&) {
    v = static_cast<Int>(p_.integer(name));
  }
  void boolean(const char* name, bool& v, const std::string&) { v = p_.boolean(name); }
  void text(const char* name, std::string& v, const std::vector<std::string>&, const std::string&) { v = p_.text(name); }
  void required_text(const char* name, std::string& v, const std::vector<std::string>&, const std::string&) { v = p_.text(name); }
  void real_list(const char* name, std::vector<double>& v, const std::string&, std::optional<double>, std::optional<double>,
                 const std::string&) {
    v = p_.real_list(name);
  }

 private:
  const ParamValues& p_;
};

}  // namespace detail

/// The parameter declarations of struct P, its member initialisers as the defaults.
template <class P>
std::vector<ParamSpec> param_specs() {
  P defaults;
  detail::SpecArchive a;
  defaults.describe(a);
  return a.specs;
}

/// P filled from checked values (every field P declares must be present).
template <class P>
P read_params(const ParamValues& values) {
  P p;
  detail::ReadArchive a(values);
  p.describe(a);
  return p;
}

}  // namespace crease
