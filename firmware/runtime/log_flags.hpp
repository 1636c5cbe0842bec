// SPDX-License-Identifier: MIT
// The flight log's command-line flags (the same in strider-sim and strider-fw, with per-program defaults), and its
// summary.json object.
#pragma once

#include <string>

#include "firmware/loaders/cli.hpp"
#include "firmware/runtime/flight_recorder.hpp"
#include "firmware/runtime/json_writer.hpp"
#include "firmware/runtime/log_sink.hpp"

namespace strider::firmware {

struct LogFlagDefaults {
  double log_rate_hz = 100.0;  ///< 0: every tick
  double budget_mb = 8192.0;
  double min_free_mb = 1024.0;
  double fault_pre_s = 120.0;
  double fault_post_s = 60.0;
};

/// --log-rate-hz, --log-budget-mb, --log-min-free-mb, --log-fault-pre-s, --log-fault-post-s, --log-flush-s.
void AddLogFlags(Cli* cli, const LogFlagDefaults& d);
/// The options those flags give (run directory, program, rate, lockstep and truth are the caller's).
LogOptions LogOptionsFromFlags(const Cli& cli);
/// summary.json "log": where the log is, what it holds, and every loss (never silent).
void LogSummaryJson(JsonWriter& j, const LogSink& log);
/// One line for a program's result line: "log_state=ok|degraded log_lost=N log_dir=...".
std::string LogResultFields(const LogSink& log);

}  // namespace strider::firmware
