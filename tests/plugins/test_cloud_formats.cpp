// The strict PCD/PLY readers (plugins/sources/file/cloud_formats.cpp): what PCL writes reads
// back as PCL reads it; small deviations other tools write are read; every malformed header is
// refused naming its field, before anything is allocated for the body; the fuzzers' regression
// corpus stays refused or read, cleanly.
#include "cloud_io.hpp"

#include <crease/error.hpp>
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using namespace crease;

namespace {
fs::path tmp(const std::string& n) { return fs::temp_directory_path() / ("crease_fmt_" + std::to_string(::getpid()) + "_" + n); }
void put(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

pcl::PointCloud<pcl::PointXYZI> grid(int w, int h) {
  pcl::PointCloud<pcl::PointXYZI> c(w, h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      auto& p = c.at(u, v);
      p.x = 0.013f * u - 0.04f;
      p.y = 0.011f * v - 0.02f;
      p.z = 0.6f + 0.03f * std::sin(0.7f * u + v);
      p.intensity = static_cast<float>(17 * u + 3 * v);
      if ((u * 3 + v) % 7 == 0) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
    }
  c.is_dense = false;
  return c;
}

void expect_same(const Cloud& ours, const pcl::PointCloud<pcl::PointXYZI>& pcl_read, const std::string& what) {
  ASSERT_EQ(ours.width, pcl_read.width) << what;
  ASSERT_EQ(ours.height, pcl_read.height) << what;
  ASSERT_EQ(ours.intensity.size(), ours.size()) << what;
  for (std::size_t i = 0; i < ours.size(); ++i) {
    const auto& p = pcl_read.points[i];
    if (!std::isfinite(p.z)) {
      EXPECT_FALSE(ours.valid(i)) << what << " point " << i;
      continue;
    }
    ASSERT_TRUE(ours.valid(i)) << what << " point " << i;
    EXPECT_FLOAT_EQ(ours.points[i].x(), p.x) << what;
    EXPECT_FLOAT_EQ(ours.points[i].y(), p.y) << what;
    EXPECT_FLOAT_EQ(ours.points[i].z(), p.z) << what;
    EXPECT_FLOAT_EQ(ours.intensity[i], p.intensity) << what;
  }
}

// The FormatError of decoding `text` as a PCD (or PLY); fails the test when it is accepted.
std::string refusal(const std::string& text, bool ply = false, io::ReadLimits limits = {}) {
  try {
    ply ? io::decode_ply(text, limits) : io::decode_pcd(text, limits);
  } catch (const io::FormatError& e) {
    return e.field() + ": " + e.what();
  }
  ADD_FAILURE() << "accepted:\n" << text.substr(0, 400);
  return "";
}

const std::string kHeader =
    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n";
const std::string kBody = "0.1 0.2 0.5\n0.2 0.3 0.6\n";
std::string with(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}
}  // namespace

TEST(CloudFormats, EveryEncodingPclWritesReadsAsPclReadsIt) {
  const auto c = grid(7, 5);
  pcl::PCDWriter pcd;
  const std::vector<std::pair<std::string, int>> encodings = {{"ascii", 0}, {"binary", 1}, {"binary_compressed", 2}};
  for (const auto& [name, k] : encodings) {
    const auto f = tmp("grid_" + name + ".pcd");
    k == 0 ? pcd.writeASCII(f.string(), c) : k == 1 ? pcd.writeBinary(f.string(), c) : pcd.writeBinaryCompressed(f.string(), c);
    pcl::PointCloud<pcl::PointXYZI> back;
    ASSERT_EQ(pcl::io::loadPCDFile(f.string(), back), 0);
    expect_same(io::read_cloud(f.string()), back, "PCD " + name);
  }
  pcl::PLYWriter ply;
  for (bool binary : {false, true}) {
    const auto f = tmp(std::string("grid_") + (binary ? "binary" : "ascii") + ".ply");
    ASSERT_EQ(ply.write(f.string(), c, binary, false), 0);
    pcl::PointCloud<pcl::PointXYZI> back;
    ASSERT_EQ(pcl::io::loadPLYFile(f.string(), back), 0);
    const Cloud ours = io::read_cloud(f.string());
    expect_same(ours, back, binary ? "PLY binary" : "PLY ascii");
    EXPECT_EQ(ours.height, 5u) << "PCL's obj_info num_cols/num_rows keep the organisation";
  }
}

TEST(CloudFormats, RealRecordingsReadAsPclReadsThem) {
  fs::path data = std::getenv("CREASE_DATA") ? fs::path(std::getenv("CREASE_DATA")) : fs::path(CREASE_SOURCE_DIR) / ".." / "shared" / "data";
  data /= "picoflexx";
  if (!fs::is_directory(data)) GTEST_SKIP() << "no recordings at " << data << " (set CREASE_DATA)";
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(data)) {
    if (e.path().extension() != ".pcd") continue;
    pcl::PCLPointCloud2 blob;
    ASSERT_EQ(pcl::io::loadPCDFile(e.path().string(), blob), 0);
    pcl::PointCloud<pcl::PointXYZ> xyz;
    pcl::fromPCLPointCloud2(blob, xyz);
    const Cloud ours = io::read_cloud(e.path().string());
    ASSERT_EQ(ours.width, blob.width);
    ASSERT_EQ(ours.height, blob.height);
    // The driver's intensity (uint16) and gray (uint8), straight from PCL's bytes.
    std::size_t intensity_at = 0, gray_at = 0;
    for (const auto& f : blob.fields) {
      if (f.name == "intensity") intensity_at = f.offset;
      if (f.name == "gray") gray_at = f.offset;
    }
    ASSERT_TRUE(intensity_at > 0 && gray_at > 0);
    for (std::size_t i = 0; i < ours.size(); ++i) {
      const auto& p = xyz.points[i];
      ASSERT_EQ(ours.valid(i), std::isfinite(p.z)) << e.path() << " " << i;
      if (ours.valid(i)) {
        ASSERT_FLOAT_EQ(ours.points[i].x(), p.x);
        ASSERT_FLOAT_EQ(ours.points[i].y(), p.y);
        ASSERT_FLOAT_EQ(ours.points[i].z(), p.z);
      }
      std::uint16_t intensity;
      std::memcpy(&intensity, blob.data.data() + i * blob.point_step + intensity_at, 2);
      ASSERT_EQ(ours.intensity[i], intensity);
      ASSERT_EQ(ours.gray[i], blob.data[i * blob.point_step + gray_at]);
    }
    ++files;
  }
  EXPECT_GT(files, 0);
}

TEST(CloudFormats, SmallDeviationsOtherToolsWriteAreRead) {
  const std::vector<std::pair<std::string, std::string>> variants = {
      {"a UTF-8 byte-order mark", "\xEF\xBB\xBF" + kHeader + kBody},
      {"lower-case keywords", with(with(kHeader, "VERSION", "version"), "DATA ascii", "data ascii") + kBody},
      {"CRLF line ends", [] {
         std::string s;
         for (char c : kHeader + kBody) s += c == '\n' ? std::string("\r\n") : std::string(1, c);
         return s;
       }()},
      {"tabs and a comment", "# written by another tool\n" + with(kHeader, "FIELDS x y z", "FIELDS\tx\ty\tz") + kBody},
      {"no COUNT and VERSION .7", with(with(kHeader, "COUNT 1 1 1\n", ""), "VERSION 0.7", "VERSION .7") + kBody},
      {"blank lines in the body", kHeader + "\n0.1 0.2 0.5\n\n0.2 0.3 0.6\n"},
  };
  for (const auto& [what, text] : variants) {
    try {
      const Cloud c = io::to_cloud(io::decode_pcd(text), what);
      EXPECT_EQ(c.size(), 2u) << what;
      EXPECT_FLOAT_EQ(c.points[1].z(), 0.6f) << what;
    } catch (const Error& e) {
      ADD_FAILURE() << what << ": " << e.what();
    }
  }
}

TEST(CloudFormats, MalformedHeadersAreRefusedNamingTheField) {
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"COUNT", "a negative COUNT", with(kHeader, "COUNT 1 1 1", "COUNT 1 -1 1") + kBody},
      {"COUNT", "COUNT 10^9", with(kHeader, "COUNT 1 1 1", "COUNT 1 1 1000000000") + kBody},
      {"COUNT", "COUNT 2^31", with(kHeader, "COUNT 1 1 1", "COUNT 2147483648 1 1") + kBody},
      {"FIELDS", "a duplicated field", with(kHeader, "FIELDS x y z", "FIELDS x y x") + kBody},
      {"SIZE", "SIZE 3", with(kHeader, "SIZE 4 4 4", "SIZE 4 3 4") + kBody},
      {"TYPE", "TYPE F with SIZE 2", with(kHeader, "SIZE 4 4 4", "SIZE 4 2 4") + kBody},
      {"SIZE", "SIZE entries missing", with(kHeader, "SIZE 4 4 4", "SIZE 4 4") + kBody},
      {"POINTS", "POINTS != WIDTH x HEIGHT", with(kHeader, "WIDTH 2", "WIDTH 3") + kBody},
      {"WIDTH", "a negative WIDTH", with(kHeader, "WIDTH 2", "WIDTH -2") + kBody},
      {"POINTS", "no points", with(with(kHeader, "WIDTH 2", "WIDTH 0"), "POINTS 2", "POINTS 0")},
      {"ORIGIN", "an unknown line before FIELDS", with(kHeader, "FIELDS", "ORIGIN 0 0 0\nFIELDS") + kBody},
      {"WIDTH", "WIDTH twice", with(kHeader, "HEIGHT 1", "WIDTH 2\nHEIGHT 1") + kBody},
      {"DATA", "no DATA line", with(kHeader, "DATA ascii\n", "")},
      {"DATA", "an unknown encoding", with(kHeader, "DATA ascii", "DATA zip") + kBody},
      {"VERSION", "VERSION 2", with(kHeader, "VERSION 0.7", "VERSION 2") + kBody},
      {"VIEWPOINT", "a short VIEWPOINT", with(kHeader, "VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 0 0 0") + kBody},
      {"DATA", "a truncated binary body", with(kHeader, "DATA ascii", "DATA binary") + std::string(13, '\0')},
      {"DATA", "a truncated ascii body", kHeader + "0.1 0.2 0.5\n"},
      {"DATA", "a value that is not a number", kHeader + "0.1 0.2 abc\n0.2 0.3 0.6\n"},
      {"DATA", "a compressed body with no size words", with(kHeader, "DATA ascii", "DATA binary_compressed") + "\x01"},
      {"DATA", "a compressed body whose sizes lie",
       with(kHeader, "DATA ascii", "DATA binary_compressed") + std::string("\xff\xff\xff\xff\x18\0\0\0", 8) + std::string(8, '\0')},
  };
  for (const auto& [field, what, text] : cases) {
    const std::string r = refusal(text);
    EXPECT_EQ(r.rfind(field + ":", 0), 0u) << what << " -> " << r;
  }
  // Through the file reader: exit-3 InputError naming the file, then the field.
  const auto f = tmp("count.pcd");
  put(f, with(kHeader, "COUNT 1 1 1", "COUNT 1 -1 1") + kBody);
  try {
    io::read_cloud(f.string());
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(f.string()), std::string::npos) << m;
    EXPECT_NE(m.find("COUNT of field 'y'"), std::string::npos) << m;
  }
}

TEST(CloudFormats, DamagedCompressedBodyIsRefused) {
  const auto c = grid(16, 8);
  const auto f = tmp("damaged.pcd");
  pcl::PCDWriter().writeBinaryCompressed(f.string(), c);
  std::ifstream in(f, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  const std::string good = s.str();
  const std::size_t body = good.find("DATA binary_compressed\n") + 23;
  int refused = 0, read = 0;
  // Flip one byte at a time through the compressed stream: each decode is refused or gives a
  // cloud of the declared size; never a crash (the sanitized build checks the memory).
  for (std::size_t at = body + 8; at < good.size(); at += 3) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x5a);
    try {
      const auto raw = io::decode_pcd(bad);
      EXPECT_EQ(raw.data.size(), raw.point_step * 16 * 8);
      ++read;
    } catch (const io::FormatError& e) {
      EXPECT_EQ(e.field(), "DATA") << e.what();
      ++refused;
    }
  }
  EXPECT_GT(refused, 0);
  // Cut short anywhere in the body.
  for (std::size_t len = body; len < good.size(); len += 7) EXPECT_FALSE(refusal(good.substr(0, len)).empty());
  std::cout << "[ damaged  ] " << refused << " one-byte flips refused, " << read << " decoded to another cloud of the same size\n";
}

TEST(CloudFormats, MalformedPlyHeadersAreRefusedNamingTheField) {
  const std::string h = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"ply", "no magic", "plx\n" + h.substr(4) + kBody},
      {"format", "version 2.0", with(h, "ascii 1.0", "ascii 2.0") + kBody},
      {"format", "no format line", with(h, "format ascii 1.0\n", "") + kBody},
      {"end_header", "no end_header", with(h, "end_header\n", "")},
      {"property", "a property before any element", "ply\nformat ascii 1.0\nproperty float x\nelement vertex 1\nend_header\n1\n"},
      {"property", "a list in the vertices", with(h, "property float z", "property list uchar float z") + kBody},
      {"property", "a duplicated property", with(h, "property float y", "property float x") + kBody},
      {"element", "no vertex element", with(h, "element vertex", "element point") + kBody},
      {"element vertex", "more vertices than crease reads", with(h, "vertex 2", "vertex 4294967295") + kBody},
      {"element vertex", "a truncated binary body", with(with(h, "ascii", "binary_little_endian"), "vertex 2", "vertex 100") + std::string(12, '\0')},
      {"element vertex", "a truncated ascii body", h + "0.1 0.2 0.5\n"},
      {"element face", "a list that runs past the end",
       "ply\nformat binary_little_endian 1.0\nelement face 1\nproperty list uchar int vertex_indices\nelement vertex 1\n"
       "property float x\nproperty float y\nproperty float z\nend_header\n" + std::string("\xff", 1) + std::string(15, '\0')},
  };
  for (const auto& [field, what, text] : cases) {
    const std::string r = refusal(text, true);
    EXPECT_EQ(r.rfind(field + ":", 0), 0u) << what << " -> " << r;
  }
  // Big-endian with a face element before the vertices is read.
  std::string be = "ply\nformat binary_big_endian 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
                   "element vertex 1\nproperty float x\nproperty float y\nproperty double z\nend_header\n";
  be += std::string("\x01\x00\x00\x00\x07", 5);
  be += std::string("\x3f\x80\x00\x00\x40\x00\x00\x00", 8);           // 1.0f, 2.0f
  be += std::string("\x3f\xe0\x00\x00\x00\x00\x00\x00", 8);           // 0.5
  const Cloud c = io::to_cloud(io::decode_ply(be), "be");
  EXPECT_FLOAT_EQ(c.points[0].x(), 1.f);
  EXPECT_FLOAT_EQ(c.points[0].y(), 2.f);
  EXPECT_FLOAT_EQ(c.points[0].z(), 0.5f);
}

TEST(CloudFormats, AHeaderCannotMakeTheReaderAllocateMuch) {
  // 10 million points declared in a 200-byte file: refused from the header alone.
  const std::string big = with(with(with(kHeader, "WIDTH 2", "WIDTH 10000000"), "POINTS 2", "POINTS 10000000"), "DATA ascii", "DATA binary");
  EXPECT_NE(refusal(big + std::string(64, '\0')).find("more points than crease reads (8388608"), std::string::npos);
  io::ReadLimits raised;
  raised.max_points = 20'000'000;
  EXPECT_NE(refusal(big + std::string(64, '\0'), false, raised).find("truncated"), std::string::npos);
  // An ascii header whose body cannot hold what it declares (2 bytes per value at least).
  EXPECT_NE(refusal(with(with(kHeader, "WIDTH 2", "WIDTH 1000000"), "POINTS 2", "POINTS 1000000") + kBody, false, raised).find("truncated"),
            std::string::npos);
  // A compressed body claiming more than LZF can expand from its size.
  const std::string lzf = with(with(with(kHeader, "WIDTH 2", "WIDTH 1000"), "POINTS 2", "POINTS 1000"), "DATA ascii", "DATA binary_compressed") +
                          std::string("\x04\0\0\0\xe0\x2e\0\0\x1f\0\0\0", 12);
  EXPECT_NE(refusal(lzf).find("more than LZF can expand"), std::string::npos);
}

TEST(CloudFormats, FuzzRegressionCorpusIsReadOrRefusedCleanly) {
  const fs::path root = fs::path(CREASE_SOURCE_DIR) / "tests" / "fuzz" / "regressions";
  int files = 0;
  for (const char* format : {"pcd", "ply"})
    for (const auto& e : fs::directory_iterator(root / format)) {
      std::ifstream in(e.path(), std::ios::binary);
      std::stringstream s;
      s << in.rdbuf();
      try {
        const auto raw = std::string(format) == "pcd" ? io::decode_pcd(s.str()) : io::decode_ply(s.str());
        io::to_cloud(raw, e.path().string());
      } catch (const Error& err) {
        EXPECT_GT(std::string(err.what()).size(), 10u) << e.path();
      }
      ++files;
    }
  EXPECT_GE(files, 20) << "the regression corpus is in tests/fuzz/regressions";
}
