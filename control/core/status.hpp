// SPDX-License-Identifier: MIT
// Small status codes returned by every RT-path call, and the init-time error type.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace strider::core {

/// Result of an RT-path call. Problems that are defects latch a fault instead (see fault.hpp).
enum class Status : std::uint8_t {
  kOk = 0,
  kInvalidInput,      ///< NaN/Inf, out-of-range or inconsistent argument; nothing was computed
  kNotInitialised,    ///< Init() was not called or failed
  kIterationLimit,    ///< an iterative solver stopped at its iteration cap; result usable but not converged
  kInfeasible,        ///< the problem has no solution satisfying its hard constraints
  kSolverFailure,     ///< the numerical solver failed (singular system, restoration failure, ...)
  kTimeout,           ///< a time budget ran out
  kUnavailable,       ///< the component was built without its backend
  kWouldBlock,        ///< non-blocking I/O had nothing to do: not an error
  kIoError,           ///< an I/O call failed
  kCapacityExceeded,  ///< more items than a fixed-capacity buffer holds
};

constexpr const char* ToString(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kInvalidInput: return "invalid input";
    case Status::kNotInitialised: return "not initialised";
    case Status::kIterationLimit: return "iteration limit";
    case Status::kInfeasible: return "infeasible";
    case Status::kSolverFailure: return "solver failure";
    case Status::kTimeout: return "timeout";
    case Status::kUnavailable: return "unavailable";
    case Status::kWouldBlock: return "would block";
    case Status::kIoError: return "I/O error";
    case Status::kCapacityExceeded: return "capacity exceeded";
  }
  return "unknown";
}

/// Thrown by init-time code (config, URDF, sockets) only, never on the RT path. The message names the offending
/// field, link or joint and the allowed range.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace strider::core
