// SPDX-License-Identifier: MIT
#include "firmware/loaders/data_dir.hpp"

#include <cstdlib>
#include <filesystem>

namespace strider::config {

std::string DataDir() {
  if (const char* env = std::getenv("STRIDER_DATA_DIR"); env != nullptr && env[0] != '\0') return env;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path().parent_path() / "share" / "strider";
    if (std::filesystem::exists(installed / "robot" / "draco3.urdf", ec)) return installed.string();
  }
  return STRIDER_SOURCE_DATA_DIR;
}

}  // namespace strider::config
