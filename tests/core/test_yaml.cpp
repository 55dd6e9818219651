// The strict YAML helper (core/src/yaml.cpp): every problem is a Diagnostic with a position,
// all are thrown at once, and yaml-cpp's own exceptions never escape.
#include <crease/yaml.hpp>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace crease;

namespace {
fs::path tmp(const std::string& n) { return fs::temp_directory_path() / ("crease_yaml_" + std::to_string(::getpid()) + "_" + n); }
}  // namespace

TEST(Yaml, ScalarParsersAreWholeStringFiniteAndInRange) {
  double d;
  long long i;
  bool b;
  EXPECT_TRUE(yaml::parse_real("0.25", d));
  EXPECT_DOUBLE_EQ(d, 0.25);
  EXPECT_TRUE(yaml::parse_real("-1e-3", d));
  for (const char* bad : {"nan", ".nan", "inf", "-inf", "1e999", "0.5m", " 1", "", "0x"}) EXPECT_FALSE(yaml::parse_real(bad, d)) << bad;
  EXPECT_TRUE(yaml::parse_integer("-42", i));
  EXPECT_EQ(i, -42);
  for (const char* bad : {"99999999999999999999", "1.5", "3x", "", " 2"}) EXPECT_FALSE(yaml::parse_integer(bad, i)) << bad;
  EXPECT_TRUE(yaml::parse_bool("false", b));
  EXPECT_FALSE(b);
  EXPECT_FALSE(yaml::parse_bool("yes", b));  // strict: true or false only
}

TEST(Yaml, CheckerCollectsEveryProblemWithItsPosition) {
  const auto f = tmp("robot.yaml");
  std::ofstream(f) << "name: [a, b]\ngain: fast\nxyz: [1, 2]\nextra: 1\ncount: 1e999\n";
  yaml::Checker c(f.string());
  const YAML::Node root = c.load(f.string());
  ASSERT_TRUE(c.ok());
  c.keys(root, {"name", "gain", "xyz", "count", "flag"}, {"flag"}, "the test file");
  EXPECT_FALSE(c.text(root, "name"));
  EXPECT_FALSE(c.real(root, "gain"));
  EXPECT_FALSE(c.reals(root, "xyz", 3));
  EXPECT_FALSE(c.integer(root, "count"));
  try {
    c.throw_if_any();
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("6 problems in " + f.string()), std::string::npos) << m;
    EXPECT_NE(m.find(f.string() + ":4:1: key 'extra': unknown key in the test file"), std::string::npos) << m;
    EXPECT_NE(m.find("key 'flag': missing required key"), std::string::npos) << m;
    EXPECT_NE(m.find(":1:7: key 'name': expected a string, got a list"), std::string::npos) << m;
    EXPECT_NE(m.find(":2:7: key 'gain': expected a finite real number, got 'fast'"), std::string::npos) << m;
    EXPECT_NE(m.find(":3:6: key 'xyz': expected a list of 3 real numbers"), std::string::npos) << m;
    EXPECT_NE(m.find("key 'count': expected an integer (64-bit), got '1e999'"), std::string::npos) << m;
  }
}

TEST(Yaml, UnreadableFilesAreDiagnosticsNotExceptions) {
  const auto dir = tmp("dir");
  fs::create_directories(dir);
  const auto syntax = tmp("syntax.yaml");
  std::ofstream(syntax) << "a: [1, 2\nb: 3\n";
  const auto big = tmp("big.yaml");
  std::ofstream(big) << std::string(yaml::kMaxFileBytes + 1, '#');
  const std::vector<std::pair<fs::path, std::string>> cases = {
      {tmp("missing.yaml"), "no such file"}, {dir, "it is a directory"}, {big, "more than a configuration file may be"},
      {syntax, "YAML syntax error"}};
  for (const auto& [path, text] : cases) {
    yaml::Checker c("x");
    EXPECT_TRUE(c.load(path.string()).IsNull());
    ASSERT_EQ(c.diagnostics().size(), 1u) << path;
    EXPECT_EQ(c.diagnostics()[0].file, path.string());
    EXPECT_NE(c.diagnostics()[0].message.find(text), std::string::npos) << c.diagnostics()[0].message;
  }
  // A file named from another (an include) is blamed where it is named.
  yaml::Checker c("main.yaml");
  YAML::Mark at;
  at.line = 4;
  at.column = 10;
  c.load(tmp("missing.yaml").string(), "main.yaml", at);
  ASSERT_EQ(c.diagnostics().size(), 1u);
  EXPECT_EQ(c.diagnostics()[0].str(), "main.yaml:5:11: key 'include': cannot read included file " + tmp("missing.yaml").string() + ": no such file");
}
