// libFuzzer harness for the point-cloud readers: one binary per format (CREASE_FUZZ_FORMAT is
// "pcd" or "ply"). The bytes are a whole file; the oracle is that decoding either gives a
// Cloud or throws crease::Error (a message) - never a crash, a hang, a sanitizer report or
// another exception. Limits are small so that a header cannot make one run slow.
#include "cloud_io.hpp"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  crease::io::ReadLimits limits;
  limits.max_points = 1 << 16;
  limits.max_body_bytes = 16u << 20;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    const crease::io::RawCloud raw = std::string_view(CREASE_FUZZ_FORMAT) == "pcd" ? crease::io::decode_pcd(bytes, limits)
                                                                                    : crease::io::decode_ply(bytes, limits);
    const crease::Cloud c = crease::io::to_cloud(raw, "fuzz");
    if (c.size() != static_cast<std::size_t>(c.width) * c.height) __builtin_trap();  // to_cloud's own contract
  } catch (const crease::Error&) {
  }
  return 0;
}
