// SPDX-License-Identifier: MIT
// The flight log writer (the log worker's side of LogSink): records -> blocks -> segment files, in a run directory
// of its own, within a disk budget and above a free-space floor, with the flight recorder's full-rate windows
// around faults. Single-threaded: only the log worker (or, in lockstep, the synchronous drain that stands in for
// it) calls it. It never throws after Open(): every failure degrades the log and is counted.
//
// Tiers: `log-NNNNNN.sfl` holds the whole run at log_rate_hz (every stream, events never decimated), rotated at
// segment_bytes. When log_rate_hz < rate_hz the `full` tier holds every tick in short segments
// (`full-NNNNNN.sfl`, full_segment_s each): the last fault_pre_s are kept as a ring, and a fault pins the
// segments from fault_pre_s before it to fault_post_s after it (renamed `fault-NNNNNN.sfl`).
//
// Budget: every .sfl file under the log root (all runs) counts. Before a block is written the oldest files are
// evicted until it fits: unpinned ones first (any run, oldest first), then the pinned fault windows; the files
// being written are never evicted. Free space: when the file system's free space would fall below
// min_free_bytes, unpinned files are evicted; if that is not enough the block is dropped (counted).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "firmware/loaders/flight_log.hpp"
#include "firmware/runtime/log_record.hpp"

namespace strider::firmware {

struct LogOptions {
  std::string program = "strider";
  std::string run_dir;  ///< write into this directory (its old .sfl files are removed first): strider-sim --out
  std::string root;     ///< else a new run directory under this log root (never overwrites), `latest` -> it
  double rate_hz = 1000.0;      ///< control rate (t = cycle / rate_hz)
  double log_rate_hz = 100.0;   ///< the whole run at this rate; >= rate_hz: every tick and no full-rate tier
  double fault_pre_s = 120.0;   ///< full rate kept before a fault [s] (0: no full-rate tier)
  double fault_post_s = 60.0;   ///< and after it [s]
  double full_segment_s = 15.0; ///< length of a full-rate segment [s of loop time]
  std::uint64_t budget_bytes = 8ULL << 30;     ///< all .sfl files under the root
  std::uint64_t min_free_bytes = 512ULL << 20; ///< free space the log leaves on its file system
  std::uint64_t segment_bytes = 32ULL << 20;   ///< rotation size of the log tier
  double flush_s = 1.0;   ///< a stream's records are written at the latest this long after the first [s]
  double fsync_s = 2.0;   ///< fdatasync period of the open files [s wall clock] (0: never)
  bool lockstep = true;   ///< flush by loop time only (deterministic files); else also by wall-clock age
  bool truth = false;     ///< declare the simulator's ground-truth stream
  std::vector<std::pair<std::string, std::string>> info;  ///< extra header info (version, scenario, seed...)
  /// Free bytes of the file system holding `dir` (tests); default statvfs.
  std::function<std::uint64_t(const std::string& dir)> free_bytes;
};

/// What the writer did; everything that was not written is counted here.
struct LogCounters {
  std::uint64_t ticks = 0;             ///< tick records received
  std::uint64_t records_written = 0;   ///< records in blocks that reached the file (all streams, both tiers)
  std::uint64_t blocks_written = 0;
  std::uint64_t bytes_written = 0;
  std::uint64_t segments = 0;          ///< files created
  std::uint64_t write_errors = 0;      ///< failed writes (ENOSPC, EFBIG, EIO...)
  std::uint64_t blocks_lost = 0;       ///< blocks not written (write errors, budget, disk low, back-off)
  std::uint64_t records_lost = 0;      ///< their records
  std::uint64_t budget_drops = 0;      ///< blocks dropped: nothing left to evict within the budget
  std::uint64_t disk_low_drops = 0;    ///< blocks dropped: free space below the floor
  std::uint64_t files_evicted = 0;     ///< by the budget or the free-space guard (oldest first)
  std::uint64_t bytes_evicted = 0;
  std::uint64_t runs_evicted = 0;      ///< previous run directories removed with their last segment
  std::uint64_t full_recycled = 0;     ///< full-rate segments older than the pre-fault window, removed
  std::uint64_t fault_windows = 0;
  std::uint64_t ring_drops = 0;        ///< copied from the sink's rings at Close
  bool full_tier = false;              ///< the full-rate tier ran
  bool full_tier_off = false;          ///< it was switched off by write errors
  bool degraded = false;               ///< something was lost
  double first_loss_t = -1.0;          ///< loop time of the first loss [s]
  std::string last_error;
  std::uint64_t bytes_on_disk = 0;     ///< this run's .sfl files at Close
  std::uint64_t root_bytes = 0;        ///< all .sfl files under the root at Close
};

class FlightRecorder {
 public:
  FlightRecorder();
  ~FlightRecorder();
  FlightRecorder(const FlightRecorder&) = delete;
  FlightRecorder& operator=(const FlightRecorder&) = delete;

  /// Creates the run directory and the first segment(s). @throws core::ConfigError (no directory, no file).
  void Open(const LogOptions& options);
  void AddTick(const LogRecord& r);
  void AddEvent(const EventRecord& e);
  void AddPlan(const PlanRecord& p);
  void AddOperator(const OperatorRecord& o);
  /// Wall-clock housekeeping (real time): flushes by wall age, fdatasync. `wall_s`: a monotonic clock [s].
  void Poll(double wall_s);
  /// Flushes everything, writes the end blocks (`end_text`), closes.
  void Close(const std::string& end_text);
  bool open() const noexcept { return open_; }
  const LogCounters& counters() const noexcept { return c_; }
  LogCounters& mutable_counters() noexcept { return c_; }
  const std::string& run_dir() const noexcept { return run_dir_; }
  const LogOptions& options() const noexcept { return opt_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  LogOptions opt_;
  LogCounters c_;
  std::string run_dir_;
  bool open_ = false;
};

/// The schema of the flight log written by the RT loop (streams, fields, units, labels, enums).
flog::Schema MakeLogSchema(bool truth);

/// Creates a new run directory `run-NNNNNN-YYYYmmddTHHMMSSZ` under `root` (mkdir: never an existing one) and
/// points `root/latest` at it. Returns its path. @throws core::ConfigError
std::string CreateRunDirectory(const std::string& root);

}  // namespace strider::firmware
