// Issue #10 as a user meets it: bad descriptors, bad clouds, bad plugins and long folder runs,
// each with its exit code and message, run through the crease executable. Only the file source
// and the test plugins are used, so the sanitized build (scripts/sanitize.sh) runs all of it.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {
struct Outcome {
  int code;
  std::string out;
  long max_rss_kb = 0;  // the crease process's peak resident memory
};
// Runs crease with the test plugins first on the search path (and `plugin_path` before them).
Outcome crease(const std::string& args, const std::string& plugin_path = "") {
  const fs::path log = fs::temp_directory_path() / ("crease_rel_" + std::to_string(::getpid()) + ".log");
  const std::string path = (plugin_path.empty() ? "" : plugin_path + ":") + CREASE_TEST_PLUGIN_DIR;
  const std::string cmd = "exec env CREASE_PLUGIN_PATH=" + path + " " CREASE_EXE " " + args + " > " + log.string() + " 2>&1";
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  struct rusage use {};
  wait4(pid, &status, 0, &use);  // `exec` in the shell: this is crease's own usage
  std::ifstream in(log);
  std::stringstream s;
  s << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, s.str(), use.ru_maxrss};
}
fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("crease_rel_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
std::string fixture(const std::string& n) { return std::string(CREASE_TEST_FIXTURES) + "/pipelines/" + n; }
// A small valid organised cloud (4 x 3, one NaN), ascii PCD.
void good_cloud(const fs::path& p) {
  std::ofstream f(p);
  f << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4\nHEIGHT 3\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 12\nDATA ascii\n";
  for (int k = 0; k < 12; ++k) f << (k == 5 ? std::string("nan nan nan") : std::to_string(0.1 * (k % 4)) + " " + std::to_string(0.1 * (k / 4)) + " 1") << "\n";
}
nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(std::ifstream(p)); }
}  // namespace

// Every fixture under tests/fixtures/pipelines/bad/ says on its first line what validation must
// print: "# expect: LINE:COL | key | text". Each exits 2 with file:line:col, the key and the text.
TEST(Reliability, EveryBadDescriptorIsAConfigErrorWithFileLineColumnAndKey) {
  int checked = 0;
  for (const auto& e : fs::directory_iterator(fixture("bad"))) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() != ".yaml" || name.rfind("bad_", 0) == 0) continue;  // bad_* are included parts
    std::ifstream in(e.path());
    std::string first;
    std::getline(in, first);
    std::smatch m;
    ASSERT_TRUE(std::regex_match(first, m, std::regex(R"(# expect: ([0-9:]*) \| ([^|]*) \| (.*))"))) << name;
    const std::string at = m[1], key = m[2].str().substr(0, m[2].str().find_last_not_of(' ') + 1), text = m[3];
    const Outcome r = crease("validate " + e.path().string());
    EXPECT_EQ(r.code, 2) << name << "\n" << r.out;
    EXPECT_EQ(r.out.find("yaml-cpp"), std::string::npos) << name << "\n" << r.out;
    EXPECT_NE(r.out.find(text), std::string::npos) << name << "\n" << r.out;
    if (!at.empty()) EXPECT_NE(r.out.find(".yaml:" + at + ":"), std::string::npos) << name << "\n" << r.out;
    if (!key.empty()) EXPECT_NE(r.out.find("key '" + key + "'"), std::string::npos) << name << "\n" << r.out;
    ++checked;
  }
  EXPECT_GE(checked, 20);
}

TEST(Reliability, FolderRunKeepsGoingPastABadFileAndLosesNothing) {
  const auto dir = temp_dir("folder");
  fs::create_directories(dir / "in");
  good_cloud(dir / "in" / "a.pcd");
  {
    std::ofstream t(dir / "in" / "b.pcd");  // a header that promises 12 points, 2 present
    t << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4\nHEIGHT 3\nPOINTS 12\nDATA ascii\n0 0 1\n0.1 0 1\n";
  }
  good_cloud(dir / "in" / "c.pcd");
  const Outcome r = crease("run " + fixture("counts_file_clouds.yaml") + " --input " + (dir / "in").string() + " --output " + (dir / "out").string());
  EXPECT_EQ(r.code, 3) << r.out;  // some frames failed
  EXPECT_NE(r.out.find("1 of 3 frames failed"), std::string::npos) << r.out;
  const auto s = read_json(dir / "out" / "summary.json");
  EXPECT_EQ(s["frames"], 3);
  EXPECT_EQ(s["failed"], 1);
  ASSERT_EQ(s["results"].size(), 3u);
  EXPECT_EQ(s["results"][1]["frame"], "b");
  EXPECT_EQ(s["results"][1]["status"], "error");
  EXPECT_NE(s["results"][1]["reason"].get<std::string>().find("truncated"), std::string::npos) << s.dump(2);
  EXPECT_NE(s["results"][1]["reason"].get<std::string>().find("b.pcd"), std::string::npos) << s.dump(2);
  for (const char* ok : {"a", "c"}) {
    const auto j = read_json(dir / "out" / ok / "result.json");
    EXPECT_EQ(j["status"], "ok") << ok;
    EXPECT_EQ(j["scalars"]["count.count"]["value"], 11.0) << j.dump(2);  // 12 points, one NaN
  }
  EXPECT_TRUE(fs::exists(dir / "out" / "b" / "result.json"));
}

TEST(Reliability, FilesDifferingOnlyInCaseGetTheirOwnFolders) {
  const auto dir = temp_dir("case");
  fs::create_directories(dir / "in");
  good_cloud(dir / "in" / "scan.pcd");
  good_cloud(dir / "in" / "scan.PCD");
  const Outcome r = crease("run " + fixture("counts_file_clouds.yaml") + " --input " + (dir / "in").string() + " --output " + (dir / "out").string());
  EXPECT_EQ(r.code, 1) << r.out;  // ran; the pipeline outputs no grasp
  EXPECT_TRUE(fs::exists(dir / "out" / "scan" / "result.json"));
  EXPECT_TRUE(fs::exists(dir / "out" / "scan_2" / "result.json"));
  const auto s = read_json(dir / "out" / "summary.json");
  EXPECT_EQ(s["frames"], 2);
}

TEST(Reliability, BenchRepeatMustBeAWholeNumber) {
  for (const char* bad : {"abc", "1x", "0", "-2", ""}) {
    const Outcome r = crease("bench " + fixture("good.yaml") + " --repeat '" + bad + "'");
    EXPECT_EQ(r.code, 2) << bad << ": " << r.out;
    EXPECT_NE(r.out.find("--repeat needs a whole number"), std::string::npos) << bad << ": " << r.out;
  }
}

TEST(Reliability, ABadManifestIsSkippedAndTheOtherPluginsLoad) {
  const auto dir = temp_dir("manifest");
  std::ofstream(dir / "broken.plugin.yaml") << "name: [not, a, name]\nkind: stage\n";
  std::ofstream(dir / "junk.plugin.yaml") << "\x01\x02: : :\n  - [\n";
  const Outcome r = crease("plugins", dir.string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("probe "), std::string::npos) << r.out;      // the others are listed
  EXPECT_NE(r.out.find("file "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("skipped plugin manifest " + (dir / "broken.plugin.yaml").string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("skipped plugin manifest " + (dir / "junk.plugin.yaml").string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("missing required key"), std::string::npos) << r.out;  // broken: no library
  // A pipeline using good plugins still validates.
  EXPECT_EQ(crease("validate " + fixture("good.yaml"), dir.string()).code, 0);
}

TEST(Reliability, TwoPluginsOfOneNameAreAnErrorNamingBothLibraries) {
  const auto dir = temp_dir("duplicate");
  const fs::path lib = fs::path(CREASE_TEST_PLUGIN_DIR) / "libcrease_test_probe.so";
  fs::copy_file(lib, dir / "libmy_probe.so");
  std::ofstream(dir / "probe.plugin.yaml") << "name: probe\nkind: stage\nlibrary: libmy_probe.so\n";
  const Outcome r = crease("validate " + fixture("good.yaml"), dir.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("plugin 'probe' is declared twice"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find((dir / "libmy_probe.so").string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("libcrease_test_probe.so"), std::string::npos) << r.out;
}

TEST(Reliability, ATruncatedPluginLibraryIsReportedNotACrash) {
  const auto dir = temp_dir("truncated");
  const fs::path lib = fs::path(CREASE_TEST_PLUGIN_DIR) / "libcrease_test_probe.so";
  std::ifstream in(lib, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir / "libcut.so", std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  std::ofstream(dir / "cut.plugin.yaml") << "name: cut\nkind: stage\nlibrary: libcut.so\n";
  const Outcome r = crease("plugins", dir.string());
  EXPECT_EQ(r.code, 3) << r.out;  // not a signal
  EXPECT_NE(r.out.find("cut"), std::string::npos);
  EXPECT_NE(r.out.find("truncated"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("probe "), std::string::npos) << r.out;
  const Outcome d = crease("describe cut", dir.string());
  EXPECT_EQ(d.code, 3) << d.out;
  EXPECT_NE(d.out.find((dir / "libcut.so").string()), std::string::npos) << d.out;
}

// A 10-million-point cloud: refused from its header by default, in bounded memory; read with
// max_points raised, at a stated cost. An all-NaN cloud is refused with a message.
TEST(Reliability, HugeAndAllNaNCloudsGetAClearMessageInBoundedMemory) {
  const auto dir = temp_dir("huge");
  const std::size_t n = 10'000'000;
  {
    std::ofstream f(dir / "huge.pcd", std::ios::binary);
    f << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << n << "\nHEIGHT 1\nPOINTS " << n << "\nDATA binary\n";
    std::vector<float> chunk(3 * 100000);
    for (std::size_t i = 0; i < chunk.size(); ++i) chunk[i] = 0.001f * static_cast<float>(i % 997);
    for (std::size_t k = 0; k < n / 100000; ++k) f.write(reinterpret_cast<const char*>(chunk.data()), static_cast<std::streamsize>(chunk.size() * 4));
  }
  // The baseline: the same pipeline on a 12-point cloud, in this run (a sanitized build has
  // a larger baseline).
  good_cloud(dir / "small.pcd");
  const Outcome small = crease("run " + fixture("counts_file_clouds.yaml") + " --input " + (dir / "small.pcd").string() + " --quiet");
  ASSERT_EQ(small.code, 1) << small.out;
  Outcome r = crease("run " + fixture("counts_file_clouds.yaml") + " --input " + (dir / "huge.pcd").string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("POINTS 10000000 is more points than crease reads (8388608"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("huge.pcd"), std::string::npos) << r.out;
  EXPECT_LT(r.max_rss_kb, small.max_rss_kb + 16 * 1024) << "refused from the header: the 114 MiB body is never read";
  std::cout << "[ figures  ] 10M-point PCD (" << fs::file_size(dir / "huge.pcd") / (1 << 20) << " MiB) refused, peak RSS "
            << r.max_rss_kb / 1024 << " MiB; a 12-point cloud " << small.max_rss_kb / 1024 << " MiB\n";
  r = crease("run " + fixture("counts_big_clouds.yaml") + " --input " + (dir / "huge.pcd").string() + " --quiet");
  EXPECT_EQ(r.code, 1) << r.out;  // read and counted; the pipeline outputs no grasp
  ASSERT_NE(r.out.find('{'), std::string::npos) << r.out;
  const auto counted = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(counted["scalars"]["count.count"]["value"], 1e7) << r.out.substr(0, 2000);
  const double per_point = (r.max_rss_kb - small.max_rss_kb) * 1024.0 / n;
  EXPECT_LT(per_point, 64) << "mapped file (12) + decoded body (12) + Cloud (12 + padding) bytes a point";
  std::cout << "[ figures  ] the same read with max_points 20000000: peak RSS " << r.max_rss_kb / 1024 << " MiB ("
            << per_point << " bytes a point above the baseline)\n";
  {
    std::ofstream f(dir / "nan.pcd");
    f << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\nnan nan nan\nnan nan nan\nnan nan nan\n";
  }
  r = crease("run " + fixture("counts_file_clouds.yaml") + " --input " + (dir / "nan.pcd").string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("no point of the cloud is finite (all NaN)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("nan.pcd"), std::string::npos) << r.out;
}

TEST(Reliability, MalformedCloudsExit3NamingFileAndField) {
  const auto dir = temp_dir("malformed");
  const std::string header = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 0 1\n";
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"count.pcd", std::regex_replace(header, std::regex("COUNT 1 1 1"), "COUNT 1 1 -4"), "COUNT of field 'z'"},
      {"dup.pcd", std::regex_replace(header, std::regex("FIELDS x y z"), "FIELDS x x z"), "FIELDS names 'x' twice"},
      {"bom_extra.pcd", "\xEF\xBB\xBF" + std::regex_replace(header, std::regex("FIELDS"), "SCALE 2\nFIELDS"), "unknown keyword 'SCALE'"},
      {"cut.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 9\nproperty float x\nproperty float y\nproperty float z\nend_header\n\1\2",
       "the binary body is truncated"},
  };
  for (const auto& [name, text, what] : cases) {
    std::ofstream(dir / name, std::ios::binary) << text;
    const Outcome r = crease("run " + fixture("counts_file_clouds.yaml") + " --input " + (dir / name).string());
    EXPECT_EQ(r.code, 3) << name << ": " << r.out;
    EXPECT_NE(r.out.find((dir / name).string()), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(what), std::string::npos) << name << ": " << r.out;
  }
}
