// libFuzzer harness for the robot-description loader (CREASE_FUZZ_WHAT "robot") and the
// controller loader ("controller"). The input is the file; the oracle: a model / controller
// or crease::Error (a ConfigError with file:line:col) - never another exception or a crash.
#include <crease/control/task_priority.hpp>
#include <crease/error.hpp>
#include <crease/robot/arm.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path file = fs::temp_directory_path() / ("crease_fuzz_" CREASE_FUZZ_WHAT "_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(file, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    if (std::string(CREASE_FUZZ_WHAT) == "robot") {
      const auto m = crease::robot::load_arm(file.string(), "left");
      if (m.dof() > 0) (void)m.forward(Eigen::VectorXd::Zero(m.dof()));
    } else {
      (void)crease::control::load_controller(file.string());
    }
  } catch (const crease::Error&) {
  }
  return 0;
}
