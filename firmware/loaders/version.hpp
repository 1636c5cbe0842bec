// SPDX-License-Identifier: MIT
// Version and build manifest printed by --version.
#pragma once

#include <string>

#include "firmware/loaders/data_dir.hpp"

namespace strider::firmware {

using config::DataDir;

/// "<program> <version> (commit <sha>, <build type>)" plus the manifest file when the image installed one.
std::string VersionText(const std::string& program);

}  // namespace strider::firmware
