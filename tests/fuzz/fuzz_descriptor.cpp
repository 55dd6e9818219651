// libFuzzer harness for the descriptor loader, includes and configuration. The input is split
// at a line "---8<---" into main.yaml and part.yaml (which main.yaml may include), written to a
// private temporary folder; then load_pipeline + Pipeline (configure) + up to two frames run on
// the test plugins (probe, probe_source, plane_maker). The oracle: success or crease::Error.
#include <crease/pipeline.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {
crease::Registry& registry() {
  static auto* r = new crease::Registry({CREASE_TEST_PLUGIN_DIR});
  return *r;
}
const fs::path& folder() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("crease_fuzz_descriptor_" + std::to_string(::getpid()));
    fs::create_directories(p / "sub");
    return p;
  }();
  return d;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string cut = "\n---8<---\n";
  const auto at = text.find(cut);
  std::ofstream(folder() / "main.yaml", std::ios::binary | std::ios::trunc) << text.substr(0, at);
  std::ofstream(folder() / "part.yaml", std::ios::binary | std::ios::trunc)
      << (at == std::string::npos ? std::string("stages: []\n") : text.substr(at + cut.size()));
  try {
    auto spec = crease::load_pipeline((folder() / "main.yaml").string(), registry());
    crease::Pipeline p(spec);
    crease::Frame f;
    for (int k = 0; k < 2 && p.next(f); ++k) p.process(f, "");
  } catch (const crease::Error&) {
  }
  return 0;
}
