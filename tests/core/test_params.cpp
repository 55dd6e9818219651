#include <crease/error.hpp>
#include <crease/param_struct.hpp>
#include <crease/params.hpp>
#include <gtest/gtest.h>

using namespace crease;

TEST(Params, RangeAndTypeChecks) {
  auto r = param_real("r", 1.0, "m", 0.0, 2.0, "doc");
  EXPECT_EQ(check_param_value(r, 1.5), "");
  EXPECT_EQ(check_param_value(r, 3LL), "value 3 is out of range [0.000000, 2.000000] m");
  EXPECT_EQ(check_param_value(r, std::string("x")), "expected a real number");
  auto i = param_int("i", 1, 1, 5, "doc");
  EXPECT_EQ(check_param_value(i, 2.5), "expected an integer");
  EXPECT_NE(check_param_value(i, 0LL), "");
  auto t = param_text("t", std::string("a"), {"a", "b"}, "doc");
  EXPECT_EQ(check_param_value(t, std::string("b")), "");
  EXPECT_EQ(check_param_value(t, std::string("c")), "'c' is not one of: a b");
  auto l = param_real_list("l", {1, 2}, "m", 0.0, 1.5, "doc");
  EXPECT_NE(check_param_value(l, std::vector<double>{1.0, 2.0}), "");
  EXPECT_EQ(check_param_value(param_bool("b", true, ""), 1LL), "expected a bool (true/false)");
}

TEST(Params, ValuesAndDefaults) {
  auto v = ParamValues::defaults({param_real("r", 1.5, "", {}, {}, ""), param_int("i", 3, {}, {}, "")});
  EXPECT_DOUBLE_EQ(v.real("r"), 1.5);
  EXPECT_DOUBLE_EQ(v.real("i"), 3.0);  // an integer reads as a real
  EXPECT_EQ(v.integer("i"), 3);
  EXPECT_THROW(v.text("r"), Error);
  EXPECT_THROW(v.real("nope"), Error);
  EXPECT_THROW(ParamValues::defaults({param_text("req", std::nullopt, {}, "")}), Error);
}

// A parameter struct declares each parameter once: its specs carry the struct's initial values
// as defaults with the declared unit, range and choices, and read_params fills every field back.
namespace {
struct Example {
  double stand_off = 0.1;
  int tries = 8;
  bool check = true;
  std::string mode = "bin";
  std::string model;
  std::vector<double> push = {0, 0, 0.25};
  template <class A>
  void describe(A& a) {
    a.real("stand_off", stand_off, "m", 0.0, 0.5, "stand-off");
    a.integer("tries", tries, 1, 100, "how many");
    a.boolean("check", check, "check it");
    a.text("mode", mode, {"bin", "recovery"}, "which task");
    a.required_text("model", model, {}, "no default");
    a.real_list("push", push, "m", -1.0, 1.0, "displacement");
  }
};
struct Twice {
  double a = 0, b = 0;
  template <class A>
  void describe(A& ar) {
    ar.real("x", a, "", {}, {}, "");
    ar.real("x", b, "", {}, {}, "");
  }
};
}  // namespace

TEST(Params, AStructDeclaresEachParameterOnce) {
  const auto specs = param_specs<Example>();
  ASSERT_EQ(specs.size(), 6u);
  EXPECT_EQ(specs[0].name, "stand_off");
  EXPECT_EQ(specs[0].unit, "m");
  EXPECT_DOUBLE_EQ(*specs[0].max, 0.5);
  EXPECT_DOUBLE_EQ(std::get<double>(*specs[0].default_value), 0.1);
  EXPECT_EQ(specs[1].type, ParamType::integer);
  EXPECT_EQ(std::get<long long>(*specs[1].default_value), 8);
  EXPECT_EQ(specs[3].choices, (std::vector<std::string>{"bin", "recovery"}));
  EXPECT_FALSE(specs[4].default_value.has_value()) << "a required text has no default";
  EXPECT_EQ(check_param_value(specs[1], 0LL), "value 0 is out of range [1.000000, 100.000000]");
  ParamValues v;
  v.set("stand_off", 0.2);
  v.set("tries", 3LL);
  v.set("check", false);
  v.set("mode", std::string("recovery"));
  v.set("model", std::string("m.pcd"));
  v.set("push", std::vector<double>{0.1, 0.2, 0.3});
  const Example e = read_params<Example>(v);
  EXPECT_DOUBLE_EQ(e.stand_off, 0.2);
  EXPECT_EQ(e.tries, 3);
  EXPECT_FALSE(e.check);
  EXPECT_EQ(e.mode, "recovery");
  EXPECT_EQ(e.model, "m.pcd");
  EXPECT_EQ(e.push, (std::vector<double>{0.1, 0.2, 0.3}));
  v = ParamValues();
  v.set("stand_off", 0.2);
  EXPECT_THROW(read_params<Example>(v), Error) << "a field with no value is an error, not its default";
  EXPECT_THROW(param_specs<Twice>(), Error);
}
