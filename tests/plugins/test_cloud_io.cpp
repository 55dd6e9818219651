#include "cloud_io.hpp"

#include <crease/error.hpp>
#include <crease/perception/synthetic_scene.hpp>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace crease;

namespace {
fs::path tmp(const std::string& n) { return fs::temp_directory_path() / ("crease_io_" + std::to_string(::getpid()) + "_" + n); }
}  // namespace

TEST(CloudIo, RoundTripKeepsOrganisationFieldsAndNaN) {
  synthetic::SceneParams p;
  p.random_ridges = 2;
  Cloud c = synthetic::render(p).cloud;
  for (bool binary : {true, false}) {
    auto f = tmp(binary ? "rt_bin.pcd" : "rt_ascii.pcd");
    io::write_pcd(f.string(), c, binary);
    Cloud r = io::read_cloud(f.string());
    EXPECT_EQ(r.width, 224u);
    EXPECT_EQ(r.height, 171u);
    ASSERT_EQ(r.size(), c.size());
    EXPECT_EQ(r.noise.size(), c.size());
    EXPECT_EQ(r.gray.size(), c.size());
    std::size_t nan_in = 0, nan_out = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      nan_in += !c.valid(i);
      nan_out += !r.valid(i);
      if (c.valid(i) && r.valid(i)) ASSERT_NEAR((c.points[i] - r.points[i]).norm(), 0, 1e-4);
    }
    EXPECT_EQ(nan_in, nan_out);
  }
}

TEST(CloudIo, SyntheticSceneIsDeterministic) {
  synthetic::SceneParams p;
  p.random_ridges = 3;
  p.seed = 11;
  Cloud a = synthetic::render(p).cloud, b = synthetic::render(p).cloud;
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.points.data(), b.points.data(), a.size() * sizeof(Eigen::Vector3f)));
  p.seed = 12;
  Cloud d = synthetic::render(p).cloud;
  EXPECT_NE(0, std::memcmp(a.points.data(), d.points.data(), a.size() * sizeof(Eigen::Vector3f)));
}

TEST(CloudIo, BadFilesAreRefusedWithPathAndReason) {
  auto expect_error = [](const fs::path& f, const std::string& text) {
    try {
      io::read_cloud(f.string());
      ADD_FAILURE() << f << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(f.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  expect_error(tmp("missing.pcd"), "no such file");
  std::ofstream(tmp("empty.pcd")).close();
  expect_error(tmp("empty.pcd"), "the file is empty");
  std::ofstream(tmp("junk.pcd")) << "hello\nworld\n";
  expect_error(tmp("junk.pcd"), "not a valid pcd file");
  std::ofstream(tmp("cloud.xyz")) << "1 2 3\n";
  expect_error(tmp("cloud.xyz"), "unknown extension");
  // Truncated: a valid ASCII header declaring more points than the data holds.
  std::ofstream(tmp("short.pcd")) << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 10\nHEIGHT 1\n"
                                     "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 10\nDATA ascii\n1 2 3\n4 5 6\n";
  try {
    io::read_cloud(tmp("short.pcd").string());
    ADD_FAILURE() << "truncated file accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("short.pcd"), std::string::npos) << e.what();
  }
  // No finite point at all.
  std::ofstream(tmp("nan.pcd")) << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                                   "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\nnan nan nan\nnan nan nan\n";
  expect_error(tmp("nan.pcd"), "no point of the cloud is finite");
}
