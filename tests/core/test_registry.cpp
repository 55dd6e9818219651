#include <crease/registry.hpp>
#include <gtest/gtest.h>

using namespace crease;

namespace {
std::string lib(const std::string& name) { return std::string(CREASE_TEST_PLUGIN_DIR) + "/lib" + name + ".so"; }
}  // namespace

TEST(Registry, ScansManifests) {
  Registry r({CREASE_TEST_PLUGIN_DIR});
  auto names = r.names();
  EXPECT_EQ(names, (std::vector<std::string>{"plane_maker", "probe", "probe_source", "unreachable_first"}));
  EXPECT_EQ(r.manifest("probe").kind, PluginKind::stage);
  EXPECT_EQ(r.manifest("unreachable_first").kind, PluginKind::selector);
}

TEST(Registry, LoadsARealPluginByPathAndCreatesIt) {
  LoadedPlugin p = Registry::load_library(lib("crease_test_probe"));
  EXPECT_EQ(p.info.name, "probe");
  ASSERT_EQ(p.info.inputs.size(), 2u);
  EXPECT_EQ(p.info.inputs[0].type, PortType::cloud);
  EXPECT_TRUE(p.info.inputs[1].optional);
  ASSERT_EQ(p.info.outputs.size(), 1u);
  EXPECT_EQ(p.info.outputs[0].type, PortType::scalar);
  auto stage = p.create_stage();
  ASSERT_TRUE(stage);
  EXPECT_THROW(p.create_source(), Error);
}

TEST(Registry, LoadIsCachedAndKeepsLibraryAlive) {
  Registry r({CREASE_TEST_PLUGIN_DIR});
  const LoadedPlugin& a = r.load("probe");
  const LoadedPlugin& b = r.load("probe");
  EXPECT_EQ(&a, &b);
  std::weak_ptr<boost::dll::shared_library> weak = a.library;
  auto s = a.create_stage();
  EXPECT_EQ(a.library.use_count(), 2);  // the registry's + the one in s's deleter
  s.reset();
  EXPECT_EQ(a.library.use_count(), 1);
  EXPECT_FALSE(weak.expired());
}

TEST(Registry, UnknownPluginNamesKnownOnes) {
  Registry r({CREASE_TEST_PLUGIN_DIR});
  try {
    r.load("prob");
    FAIL();
  } catch (const UnknownPluginError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("did you mean 'probe'"), std::string::npos) << m;
    EXPECT_NE(m.find("plane_maker, probe, probe_source"), std::string::npos) << m;
  }
}

TEST(Registry, MissingEntryPointIsAClearError) {
  try {
    Registry::load_library(lib("crease_test_no_entry"));
    FAIL();
  } catch (const PluginLoadError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("libcrease_test_no_entry.so"), std::string::npos) << m;
    EXPECT_NE(m.find("no crease_plugin_entry symbol"), std::string::npos) << m;
  }
}

TEST(Registry, AbiMismatchIsAClearError) {
  try {
    Registry::load_library(lib("crease_test_bad_abi"));
    FAIL();
  } catch (const PluginLoadError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("built for ABI 'crease-0.0.0|other-compiler'"), std::string::npos) << m;
    EXPECT_NE(m.find(core_abi_tag()), std::string::npos) << m;
  }
}

TEST(Registry, MissingFileAndNotALibraryNamePathAndReason) {
  try {
    Registry::load_library("/nonexistent/libx.so");
    FAIL();
  } catch (const PluginLoadError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/libx.so: no such file"), std::string::npos) << e.what();
  }
  try {
    Registry::load_library(std::string(CREASE_TEST_PLUGIN_DIR) + "/probe.plugin.yaml");
    FAIL();
  } catch (const PluginLoadError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("probe.plugin.yaml"), std::string::npos) << m;
    EXPECT_NE(m.find("cannot load plugin library"), std::string::npos) << m;
  }
}

TEST(Registry, AbiTagNamesVersionAndCompiler) {
  std::string tag = core_abi_tag();
  EXPECT_EQ(tag.rfind("crease-" CREASE_VERSION_STRING "|", 0), 0u) << tag;
  EXPECT_NE(tag.find("eigen-align"), std::string::npos);
}
