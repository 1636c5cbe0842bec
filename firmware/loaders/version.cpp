// SPDX-License-Identifier: MIT
#include "firmware/loaders/version.hpp"

#include <fstream>
#include <sstream>

namespace strider::firmware {

std::string VersionText(const std::string& program) {
  std::ostringstream os;
  os << program << " " << STRIDER_VERSION << " (commit " << STRIDER_GIT_COMMIT << ", " << STRIDER_BUILD_TYPE
     << ", " << STRIDER_COMPILER << ")\n";
  std::ifstream manifest(DataDir() + "/MANIFEST");
  if (manifest) os << manifest.rdbuf();
  return os.str();
}

}  // namespace strider::firmware
