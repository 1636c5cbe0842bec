// SPDX-License-Identifier: MIT
#include "firmware/runtime/log_flags.hpp"

#include <cmath>
#include <sstream>

namespace strider::firmware {

void AddLogFlags(Cli* cli, const LogFlagDefaults& d) {
  cli->AddDouble("--log-rate-hz", 0.0, 100000.0,
                 "flight log: the whole run at this rate (0: every tick; the full rate is kept around faults)",
                 d.log_rate_hz);
  cli->AddDouble("--log-budget-mb", 1.0, 1e9, "flight log: disk budget of every run's log under the log root [MB]",
                 d.budget_mb);
  cli->AddDouble("--log-min-free-mb", 0.0, 1e9, "flight log: free space left on the log's file system [MB]",
                 d.min_free_mb);
  cli->AddDouble("--log-fault-pre-s", 0.0, 3600.0, "flight log: full rate kept before a fault [s]", d.fault_pre_s);
  cli->AddDouble("--log-fault-post-s", 0.0, 3600.0, "flight log: full rate kept after a fault [s]", d.fault_post_s);
  cli->AddDouble("--log-flush-s", 0.05, 60.0,
                 "flight log: records reach the file at the latest this long after they were made [s]", 1.0);
}

LogOptions LogOptionsFromFlags(const Cli& cli) {
  LogOptions o;
  o.log_rate_hz = cli.num("--log-rate-hz");
  o.budget_bytes = static_cast<std::uint64_t>(std::llround(cli.num("--log-budget-mb") * 1048576.0));
  o.min_free_bytes = static_cast<std::uint64_t>(std::llround(cli.num("--log-min-free-mb") * 1048576.0));
  o.fault_pre_s = cli.num("--log-fault-pre-s");
  o.fault_post_s = cli.num("--log-fault-post-s");
  o.flush_s = cli.num("--log-flush-s");
  return o;
}

void LogSummaryJson(JsonWriter& j, const LogSink& log) {
  const LogCounters& c = log.counters();
  j.BeginObject("log");
  j.String("dir", log.run_dir());
  j.String("state", c.degraded ? "degraded" : "ok");
  j.Integer("ticks", static_cast<long long>(c.ticks));
  j.Integer("records_written", static_cast<long long>(c.records_written));
  j.Integer("blocks_written", static_cast<long long>(c.blocks_written));
  j.Integer("bytes_written", static_cast<long long>(c.bytes_written));
  j.Integer("bytes_on_disk", static_cast<long long>(c.bytes_on_disk));
  j.Integer("root_bytes", static_cast<long long>(c.root_bytes));
  j.Integer("segments", static_cast<long long>(c.segments));
  j.Bool("full_rate_tier", c.full_tier);
  j.Integer("fault_windows", static_cast<long long>(c.fault_windows));
  j.Integer("ring_drops", static_cast<long long>(log.drops()));
  j.Integer("write_errors", static_cast<long long>(c.write_errors));
  j.Integer("blocks_lost", static_cast<long long>(c.blocks_lost));
  j.Integer("records_lost", static_cast<long long>(c.records_lost));
  j.Integer("budget_drops", static_cast<long long>(c.budget_drops));
  j.Integer("disk_low_drops", static_cast<long long>(c.disk_low_drops));
  j.Integer("files_evicted", static_cast<long long>(c.files_evicted));
  j.Integer("bytes_evicted", static_cast<long long>(c.bytes_evicted));
  j.Integer("runs_evicted", static_cast<long long>(c.runs_evicted));
  j.Integer("full_segments_recycled", static_cast<long long>(c.full_recycled));
  j.Bool("full_rate_tier_off", c.full_tier_off);
  j.Number("first_loss_t_s", c.first_loss_t);
  j.String("last_error", c.last_error);
  j.EndObject();
}

std::string LogResultFields(const LogSink& log) {
  const LogCounters& c = log.counters();
  std::ostringstream o;
  o << "log_state=" << (c.degraded ? "degraded" : "ok") << " log_records_lost=" << c.records_lost
    << " log_write_errors=" << c.write_errors << " log_ring_drops=" << log.drops()
    << " log_bytes=" << c.bytes_on_disk;
  return o.str();
}

}  // namespace strider::firmware
