#include <crease/error.hpp>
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
