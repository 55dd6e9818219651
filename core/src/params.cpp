#include <crease/error.hpp>
#include <crease/params.hpp>

#include <cmath>
#include <sstream>

namespace crease {

const char* param_type_name(ParamType t) {
  switch (t) {
    case ParamType::boolean: return "bool";
    case ParamType::integer: return "int";
    case ParamType::real: return "real";
    case ParamType::text: return "string";
    case ParamType::real_list: return "list of real";
  }
  return "?";
}

std::string param_value_str(const ParamValue& v) {
  std::ostringstream s;
  if (auto b = std::get_if<bool>(&v)) s << (*b ? "true" : "false");
  else if (auto i = std::get_if<long long>(&v)) s << *i;
  else if (auto d = std::get_if<double>(&v)) s << *d;
  else if (auto t = std::get_if<std::string>(&v)) s << '"' << *t << '"';
  else if (auto l = std::get_if<std::vector<double>>(&v)) {
    s << '[';
    for (size_t k = 0; k < l->size(); ++k) s << (k ? ", " : "") << (*l)[k];
    s << ']';
  }
  return s.str();
}

ParamSpec param_real(std::string name, double def, std::string unit, std::optional<double> min,
                     std::optional<double> max, std::string doc) {
  return ParamSpec{std::move(name), ParamType::real, ParamValue(def), std::move(unit), min, max, {}, std::move(doc)};
}
ParamSpec param_int(std::string name, long long def, std::optional<double> min,
                    std::optional<double> max, std::string doc) {
  return ParamSpec{std::move(name), ParamType::integer, ParamValue(def), "", min, max, {}, std::move(doc)};
}
ParamSpec param_bool(std::string name, bool def, std::string doc) {
  return ParamSpec{std::move(name), ParamType::boolean, ParamValue(def), "", std::nullopt, std::nullopt, {}, std::move(doc)};
}
ParamSpec param_text(std::string name, std::optional<std::string> def,
                     std::vector<std::string> choices, std::string doc) {
  ParamSpec s{std::move(name), ParamType::text, std::nullopt, "", std::nullopt, std::nullopt, std::move(choices), std::move(doc)};
  if (def) s.default_value = ParamValue(*def);
  return s;
}
ParamSpec param_real_list(std::string name, std::vector<double> def, std::string unit,
                          std::optional<double> min, std::optional<double> max, std::string doc) {
  return ParamSpec{std::move(name), ParamType::real_list, ParamValue(std::move(def)), std::move(unit), min, max, {}, std::move(doc)};
}

const ParamValue& ParamValues::get(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw Error("parameter '" + name + "' was not declared by the plugin");
  return it->second;
}
double ParamValues::real(const std::string& name) const {
  const auto& v = get(name);
  if (auto i = std::get_if<long long>(&v)) return static_cast<double>(*i);
  if (auto d = std::get_if<double>(&v)) return *d;
  throw Error("parameter '" + name + "' is not a real number");
}
long long ParamValues::integer(const std::string& name) const {
  if (auto i = std::get_if<long long>(&get(name))) return *i;
  throw Error("parameter '" + name + "' is not an integer");
}
bool ParamValues::boolean(const std::string& name) const {
  if (auto b = std::get_if<bool>(&get(name))) return *b;
  throw Error("parameter '" + name + "' is not a bool");
}
const std::string& ParamValues::text(const std::string& name) const {
  if (auto t = std::get_if<std::string>(&get(name))) return *t;
  throw Error("parameter '" + name + "' is not a string");
}
const std::vector<double>& ParamValues::real_list(const std::string& name) const {
  if (auto l = std::get_if<std::vector<double>>(&get(name))) return *l;
  throw Error("parameter '" + name + "' is not a list of reals");
}

ParamValues ParamValues::defaults(const std::vector<ParamSpec>& specs) {
  ParamValues p;
  for (const auto& s : specs) {
    if (!s.default_value) throw Error("parameter '" + s.name + "' has no default; it must be set");
    p.set(s.name, *s.default_value);
  }
  return p;
}

std::string check_param_value(const ParamSpec& spec, const ParamValue& v) {
  auto range = [&](double x) -> std::string {
    std::ostringstream s;
    if ((spec.min && x < *spec.min) || (spec.max && x > *spec.max)) {
      s << "value " << x << " is out of range [" << (spec.min ? std::to_string(*spec.min) : "-inf")
        << ", " << (spec.max ? std::to_string(*spec.max) : "inf") << "]";
      if (!spec.unit.empty()) s << " " << spec.unit;
    }
    return s.str();
  };
  switch (spec.type) {
    case ParamType::boolean:
      if (!std::holds_alternative<bool>(v)) return "expected a bool (true/false)";
      return "";
    case ParamType::integer:
      if (!std::holds_alternative<long long>(v)) return "expected an integer";
      return range(static_cast<double>(std::get<long long>(v)));
    case ParamType::real:
      if (std::holds_alternative<long long>(v)) return range(static_cast<double>(std::get<long long>(v)));
      if (!std::holds_alternative<double>(v)) return "expected a real number";
      if (!std::isfinite(std::get<double>(v))) return "expected a finite real number, got " + std::to_string(std::get<double>(v));
      return range(std::get<double>(v));
    case ParamType::text: {
      if (!std::holds_alternative<std::string>(v)) return "expected a string";
      const auto& t = std::get<std::string>(v);
      if (!spec.choices.empty()) {
        for (const auto& c : spec.choices)
          if (c == t) return "";
        std::string m = "'" + t + "' is not one of:";
        for (const auto& c : spec.choices) m += " " + c;
        return m;
      }
      return "";
    }
    case ParamType::real_list:
      if (!std::holds_alternative<std::vector<double>>(v)) return "expected a list of real numbers";
      for (double x : std::get<std::vector<double>>(v)) {
        auto e = range(x);
        if (!e.empty()) return e;
      }
      return "";
  }
  return "unknown parameter type";
}

}  // namespace crease
