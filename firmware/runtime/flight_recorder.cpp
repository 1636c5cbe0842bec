// SPDX-License-Identifier: MIT
#include "firmware/runtime/flight_recorder.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <string_view>

#include "control/core/fault.hpp"
#include "control/core/status.hpp"

namespace strider::firmware {
namespace fs = std::filesystem;
namespace {

constexpr std::size_t kMaxBlockRaw = 64u << 10;  // a stream's pending records are written at this size
constexpr int kStreams = 8;

std::size_t Slot(LogStream s) { return static_cast<std::size_t>(s) - 1; }

double MtimeOf(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return 0.0;
  return static_cast<double>(st.st_mtim.tv_sec) + static_cast<double>(st.st_mtim.tv_nsec) * 1e-9;
}

std::uint64_t SizeOf(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return 0;
  return static_cast<std::uint64_t>(st.st_size);
}

std::uint64_t StatvfsFree(const std::string& dir) {
  struct statvfs v {};
  if (::statvfs(dir.c_str(), &v) != 0) return ~std::uint64_t{0};
  return static_cast<std::uint64_t>(v.f_bavail) * static_cast<std::uint64_t>(v.f_frsize);
}

/// Run number of a directory name "run-NNNNNN-...", or -1.
long long RunNumber(const std::string& name) {
  if (name.rfind("run-", 0) != 0) return -1;
  long long n = 0;
  std::size_t i = 4;
  if (i >= name.size() || name[i] < '0' || name[i] > '9') return -1;
  while (i < name.size() && name[i] >= '0' && name[i] <= '9') n = n * 10 + (name[i++] - '0');
  return n;
}

std::string UtcStamp(bool compact) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, compact ? "%Y%m%dT%H%M%SZ" : "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void CopyText(char* dst, std::size_t cap, std::string_view s) {
  const std::size_t n = std::min(cap - 1, s.size());
  std::memcpy(dst, s.data(), n);
  std::memset(dst + n, 0, cap - n);
}

std::string Token(std::string s) {
  for (char& c : s)
    if (c == ' ' || c == '\t' || c == '\n') c = '_';
  return s;
}

}  // namespace

// ---- Schema -------------------------------------------------------------------------------------------------

flog::Schema MakeLogSchema(bool truth) {
  using flog::StreamBuilder;
  flog::Schema s;
  std::vector<std::string> joints;
  for (int i = 0; i < kLogJoints; ++i)
    joints.emplace_back(core::kJointNames[static_cast<std::size_t>(core::kActuatedJoint[static_cast<std::size_t>(i)])]);
  s.labels["joint"] = joints;
  s.labels["xyz"] = {"x", "y", "z"};
  s.labels["xyzw"] = {"x", "y", "z", "w"};
  s.labels["foot"] = {"l", "r"};
  s.enums["mode"] = {{0, "init"}, {1, "damping"}, {2, "stand"}, {3, "walk"}};
  auto& faults = s.enums["fault"];
  for (int id = 0; id < static_cast<int>(core::FaultId::kCount); ++id)
    faults.emplace_back(id, core::ToString(static_cast<core::FaultId>(id)));
  s.enums["code.fault"] = faults;
  s.enums["code.mode"] = s.enums["mode"];
  s.enums["code.log"] = {{1, "degraded"}, {2, "recovered"}, {3, "full_tier_off"}, {4, "fault_window"},
                         {5, "evicted"}};
  s.enums["code.operator_verdict"] = {{0, "accepted"}, {1, "rejected"}, {2, "expired"}};
  s.enums["event_kind"] = {{1, "run_start"}, {2, "run_end"}, {3, "mode"}, {4, "fault"}, {5, "log"},
                           {6, "ring_drops"}, {7, "marker"}, {16, "operator_command"}, {17, "operator_verdict"}};
  auto& status = s.enums["status"];
  for (int v = 0; v <= static_cast<int>(core::Status::kCapacityExceeded); ++v)
    status.emplace_back(v, Token(core::ToString(static_cast<core::Status>(v))));
  s.enums["shape"] = {{0, "sphere"}, {1, "cylinder"}, {2, "box"}};
  s.enums["plan_kind"] = {{0, "nominal"}, {1, "planned"}};

  {
    StreamBuilder<StateRecord> b(static_cast<std::uint16_t>(LogStream::kState), "state", "tick");
    b.Add(&StateRecord::cycle, "cycle").Add(&StateRecord::t, "t", "s").Add(&StateRecord::mode, "mode", "enum:mode");
    b.Add(&StateRecord::faults, "faults", "mask:fault");
    // Scalar fields named as the columns of the old log.csv (floats of the arrays, by offset).
    const auto base = [](const StateRecord& r, const float* p) {
      return static_cast<std::uint32_t>(reinterpret_cast<const unsigned char*>(p) -
                                        reinterpret_cast<const unsigned char*>(&r));
    };
    flog::StreamSchema st = b.Build();
    const StateRecord r{};
    auto f3 = [&](const float* p, const char* x, const char* y, const char* z, const char* unit) {
      const char* names[3] = {x, y, z};
      for (std::uint32_t i = 0; i < 3; ++i) {
        flog::Field f;
        f.name = names[i];
        f.type = flog::FieldType::kF32;
        f.offset = base(r, p) + 4 * i;
        f.unit = unit;
        st.fields.push_back(f);
      }
    };
    f3(r.est, "est_x", "est_y", "est_z", "m");
    f3(r.rpy, "roll", "pitch", "yaw", "rad");
    f3(r.est_v, "est_vx", "est_vy", "est_vz", "m/s");
    f3(r.com, "com_x", "com_y", "com_z", "m");
    f3(r.com_ref, "com_ref_x", "com_ref_y", "com_ref_z", "m");
    f3(r.foot[0], "lfoot_x", "lfoot_y", "lfoot_z", "m");
    f3(r.foot[1], "rfoot_x", "rfoot_y", "rfoot_z", "m");
    f3(r.foot_ref[0], "lfoot_ref_x", "lfoot_ref_y", "lfoot_ref_z", "m");
    f3(r.foot_ref[1], "rfoot_ref_x", "rfoot_ref_y", "rfoot_ref_z", "m");
    StreamBuilder<StateRecord> rest(0, "", "");
    rest.Add(&StateRecord::stance, "stance", "-", 1.0, "foot");
    flog::Field stance_l = rest.Build().fields[0], stance_r = stance_l;
    stance_l.name = "stance_l";
    stance_l.count = 1;
    stance_r.name = "stance_r";
    stance_r.count = 1;
    stance_r.offset += 1;
    st.fields.push_back(stance_l);
    st.fields.push_back(stance_r);
    flog::Field fz_l;
    fz_l.name = "fz_l";
    fz_l.offset = base(r, r.fz);
    fz_l.unit = "N";
    flog::Field fz_r = fz_l;
    fz_r.name = "fz_r";
    fz_r.offset += 4;
    st.fields.push_back(fz_l);
    st.fields.push_back(fz_r);
    StreamBuilder<StateRecord> m(0, "", "");
    m.Add(&StateRecord::mpc_seq, "mpc_seq").Add(&StateRecord::mpc_age, "mpc_age", "s");
    m.Add(&StateRecord::plan_seq, "plan_seq").Add(&StateRecord::mpc_solved, "mpc_solved");
    m.Add(&StateRecord::mpc_iterations, "mpc_iterations").Add(&StateRecord::planner_ran, "planner_ran");
    m.Add(&StateRecord::planner_iterations, "planner_iterations");
    m.Add(&StateRecord::planner_clearance, "planner_clearance", "m");
    m.Add(&StateRecord::planner_safe, "planner_safe").Add(&StateRecord::wbc_iterations, "wbc_iterations");
    m.Add(&StateRecord::wbc_status, "wbc_status", "enum:status");
    m.Add(&StateRecord::planner_status, "planner_status", "enum:status");
    for (const auto& f : m.Build().fields) st.fields.push_back(f);
    s.streams.push_back(st);
  }
  if (truth) {
    StreamBuilder<TruthRecord> b(static_cast<std::uint16_t>(LogStream::kTruth), "truth", "tick");
    b.Add(&TruthRecord::cycle, "cycle");
    flog::StreamSchema st = b.Build();
    const TruthRecord r{};
    auto off = [&r](const void* p) {
      return static_cast<std::uint32_t>(static_cast<const unsigned char*>(p) -
                                        reinterpret_cast<const unsigned char*>(&r));
    };
    auto f = [&](const char* name, const float* p, const char* unit) {
      flog::Field x;
      x.name = name;
      x.offset = off(p);
      x.unit = unit;
      st.fields.push_back(x);
    };
    f("true_x", &r.base[0], "m"), f("true_y", &r.base[1], "m"), f("true_z", &r.base[2], "m");
    f("true_qx", &r.quat[0], "-"), f("true_qy", &r.quat[1], "-"), f("true_qz", &r.quat[2], "-");
    f("true_qw", &r.quat[3], "-");
    f("true_vx", &r.vel[0], "m/s"), f("true_vy", &r.vel[1], "m/s"), f("true_vz", &r.vel[2], "m/s");
    f("true_com_x", &r.com[0], "m"), f("true_com_y", &r.com[1], "m"), f("true_com_z", &r.com[2], "m");
    f("true_lfoot_x", &r.foot[0][0], "m"), f("true_lfoot_y", &r.foot[0][1], "m");
    f("true_lfoot_z", &r.foot[0][2], "m");
    f("true_rfoot_x", &r.foot[1][0], "m"), f("true_rfoot_y", &r.foot[1][1], "m");
    f("true_rfoot_z", &r.foot[1][2], "m");
    f("clearance", &r.clearance, "m");
    // The world's obstacle centres as scalars o<i>_<axis> (the old log.csv named the first two so).
    for (int i = 0; i < kLogObstacles; ++i)
      for (int a = 0; a < 3; ++a) {
        flog::Field x;
        x.name = "o" + std::to_string(i) + "_" + "xyz"[a];
        x.offset = off(&r.obstacle[i][a]);
        x.unit = "m";
        st.fields.push_back(x);
      }
    StreamBuilder<TruthRecord> c(0, "", "");
    c.Add(&TruthRecord::obstacles, "obstacles");
    st.fields.push_back(c.Build().fields[0]);
    s.streams.push_back(st);
  }
  {
    StreamBuilder<JointsRecord> b(static_cast<std::uint16_t>(LogStream::kJoints), "joints", "tick");
    b.Add(&JointsRecord::cycle, "cycle");
    b.Add(&JointsRecord::q, "q", "rad", kLogQScale, "joint").Add(&JointsRecord::qd, "qd", "rad/s", kLogQdScale, "joint");
    b.Add(&JointsRecord::tau, "tau", "N.m", kLogTauScale, "joint");
    b.Add(&JointsRecord::q_des, "q_des", "rad", kLogQScale, "joint");
    b.Add(&JointsRecord::qd_des, "qd_des", "rad/s", kLogQdScale, "joint");
    b.Add(&JointsRecord::tau_ff, "tau_ff", "N.m", kLogTauScale, "joint");
    b.Add(&JointsRecord::kp, "kp", "N.m/rad", 1.0, "joint").Add(&JointsRecord::kd, "kd", "N.m.s/rad", 1.0, "joint");
    b.Add(&JointsRecord::temperature, "temperature", "degC", 0.01, "joint");
    b.Add(&JointsRecord::error_flags, "error_flags", "bits", 1.0, "joint");
    b.Add(&JointsRecord::age, "age", "cycles", 1.0, "joint");
    s.streams.push_back(b.Build());
  }
  {
    StreamBuilder<ObstaclesRecord> b(static_cast<std::uint16_t>(LogStream::kObstacles), "obstacles", "tick");
    b.Add(&ObstaclesRecord::cycle, "cycle").Add(&ObstaclesRecord::t_meas, "t_meas", "s");
    b.Add(&ObstaclesRecord::count, "count");
    flog::StreamSchema st = b.Build();
    const ObstaclesRecord r{};
    auto arr = [&](const char* name, const float* p, const char* unit) {
      flog::Field x;
      x.name = name;
      x.count = kLogObstacles;
      x.offset = static_cast<std::uint32_t>(reinterpret_cast<const unsigned char*>(p) -
                                            reinterpret_cast<const unsigned char*>(&r));
      x.unit = unit;
      st.fields.push_back(x);
    };
    arr("px", r.p[0], "m"), arr("py", r.p[1], "m"), arr("pz", r.p[2], "m");
    arr("vx", r.v[0], "m/s"), arr("vy", r.v[1], "m/s"), arr("vz", r.v[2], "m/s");
    arr("sx", r.size[0], "m"), arr("sy", r.size[1], "m"), arr("sz", r.size[2], "m");
    StreamBuilder<ObstaclesRecord> c(0, "", "");
    c.Add(&ObstaclesRecord::id, "id").Add(&ObstaclesRecord::shape, "shape", "enum:shape");
    for (const auto& f : c.Build().fields) st.fields.push_back(f);
    s.streams.push_back(st);
  }
  {
    StreamBuilder<TimingRecord> b(static_cast<std::uint16_t>(LogStream::kTiming), "timing", "tick");
    b.Add(&TimingRecord::cycle, "cycle").Add(&TimingRecord::mono_ns, "mono_ns", "ns");
    b.Add(&TimingRecord::tick_us, "tick_us", "us").Add(&TimingRecord::wbc_us, "wbc_us", "us");
    b.Add(&TimingRecord::planner_us, "planner_us", "us").Add(&TimingRecord::mpc_solve_ms, "mpc_solve_ms", "ms");
    s.streams.push_back(b.Build());
  }
  {
    StreamBuilder<PlanRecord> b(static_cast<std::uint16_t>(LogStream::kPlan), "plan", "change");
    b.Add(&PlanRecord::cycle, "cycle").Add(&PlanRecord::seq, "seq").Add(&PlanRecord::kind, "kind", "enum:plan_kind");
    b.Add(&PlanRecord::count, "count").Add(&PlanRecord::foot, "foot", "enum:foot");
    b.Add(&PlanRecord::x, "x", "m").Add(&PlanRecord::y, "y", "m").Add(&PlanRecord::z, "z", "m");
    b.Add(&PlanRecord::yaw, "yaw", "rad");
    b.Add(&PlanRecord::t_touchdown, "t_touchdown", "s").Add(&PlanRecord::t_liftoff, "t_liftoff", "s");
    s.streams.push_back(b.Build());
  }
  {
    StreamBuilder<EventRecord> b(static_cast<std::uint16_t>(LogStream::kEvents), "events", "event");
    b.Add(&EventRecord::cycle, "cycle").Add(&EventRecord::kind, "kind", "enum:event_kind");
    b.Add(&EventRecord::code, "code", "enum:code.<kind>").Add(&EventRecord::index, "index");
    b.Add(&EventRecord::value, "value").Add(&EventRecord::value2, "value2").Add(&EventRecord::text, "text");
    s.streams.push_back(b.Build());
  }
  {
    StreamBuilder<OperatorRecord> b(static_cast<std::uint16_t>(LogStream::kOperator), "operator", "event");
    b.Add(&OperatorRecord::cycle, "cycle").Add(&OperatorRecord::seq, "seq");
    b.Add(&OperatorRecord::t_received, "t_received", "s").Add(&OperatorRecord::command, "command");
    b.Add(&OperatorRecord::verdict, "verdict", "enum:code.operator_verdict").Add(&OperatorRecord::auth, "auth");
    b.Add(&OperatorRecord::reason, "reason").Add(&OperatorRecord::args, "args");
    b.Add(&OperatorRecord::sender, "sender").Add(&OperatorRecord::name, "name");
    s.streams.push_back(b.Build());
  }
  return s;
}

std::string CreateRunDirectory(const std::string& root) {
  std::error_code ec;
  fs::create_directories(root, ec);
  if (ec) throw core::ConfigError("log root: cannot create '" + root + "': " + ec.message());
  long long next = 1;
  for (const auto& e : fs::directory_iterator(root, ec))
    next = std::max(next, RunNumber(e.path().filename().string()) + 1);
  {  // the counter survives the eviction of every run directory
    std::ifstream in(root + "/run_counter");
    long long c = 0;
    if (in >> c) next = std::max(next, c + 1);
  }
  const std::string stamp = UtcStamp(true);
  for (int attempt = 0; attempt < 1000; ++attempt, ++next) {
    char name[64];
    std::snprintf(name, sizeof name, "run-%06lld-%s", next, stamp.c_str());
    const std::string dir = root + "/" + name;
    if (::mkdir(dir.c_str(), 0755) == 0) {
      {
        std::ofstream o(root + "/run_counter.tmp");
        o << next << "\n";
      }
      std::rename((root + "/run_counter.tmp").c_str(), (root + "/run_counter").c_str());
      const std::string tmp = root + "/.latest.tmp";
      ::unlink(tmp.c_str());
      if (::symlink(name, tmp.c_str()) == 0) std::rename(tmp.c_str(), (root + "/latest").c_str());
      return dir;
    }
    if (errno != EEXIST) throw core::ConfigError("log root: cannot create '" + dir + "': " + std::strerror(errno));
  }
  throw core::ConfigError("log root: no free run directory name under '" + root + "'");
}

// ---- The writer ---------------------------------------------------------------------------------------------

struct FlightRecorder::Impl {
  struct Pending {
    std::uint16_t id = 0;
    std::uint32_t size = 0;
    bool declared = false;
    std::vector<std::uint8_t> buf;
    std::uint32_t count = 0;
    std::uint64_t first_cycle = 0;
    double first_t = 0.0, first_wall = -1.0;
  };
  struct File {  // a segment on disk (ours or a previous run's)
    std::string path;
    std::uint64_t bytes = 0;
    double mtime = 0.0;
    bool pinned = false;
    bool ours = false;
    int tier = 0;  // 0 log, 1 full
    double t0 = 0.0, t1 = 0.0;
  };
  struct Tier {
    const char* prefix = "log";
    int index = 0;
    bool enabled = false;
    int fd = -1;
    std::string path;
    bool pinned = false;
    std::uint64_t seq = 0, bytes = 0, next_segment = 0;
    double t0 = 0.0, t1 = 0.0;
    std::array<Pending, kStreams> streams;
    double retry_after = -1e300;  // loop time before which writes are not tried after a failure
    double last_sync_wall = 0.0;
    bool dirty = false;
    std::uint8_t last_obstacles = 0;
  };

  LogOptions opt;
  LogCounters* c = nullptr;
  flog::Schema schema;
  std::string run_dir, root_dir;  // root_dir: what the budget covers
  flog::BlockEncoder enc{3};
  std::vector<std::uint8_t> block;
  Tier tiers[2];
  std::vector<File> ledger;  // closed files counted by the budget (ours and previous runs'), not the open ones
  std::uint64_t used = 0;    // ledger + open files
  std::uint64_t divisor = 1;
  std::uint64_t segment_bytes = 0;  // at most 1/8 of the budget, so that rotation and eviction keep it
  double now_t = 0.0, now_wall = 0.0;
  double pinned_until = -1e300;
  std::uint64_t free_est = ~std::uint64_t{0};
  double free_checked_wall = -1e300;
  std::uint64_t free_written = 0;
  std::uint64_t last_ring_drops = 0;
  bool warned = false;

  std::uint64_t Free() {
    const double t = opt.lockstep ? now_t : now_wall;
    if (t - free_checked_wall >= 0.5 || free_est == ~std::uint64_t{0}) {
      free_est = opt.free_bytes ? opt.free_bytes(run_dir) : StatvfsFree(run_dir);
      free_checked_wall = t;
      free_written = 0;
    }
    return free_est > free_written ? free_est - free_written : 0;
  }

  /// Counts a loss. `why` == nullptr: a loss while backing off after a write error (last_error keeps that error).
  void Lose(Tier& tr, std::uint32_t records, const char* why) {
    ++c->blocks_lost;
    c->records_lost += records;
    if (!c->degraded) {
      c->degraded = true;
      c->first_loss_t = now_t;
    }
    if (why == nullptr) why = "backing off after a write error";
    else c->last_error = why;
    if (!warned) {
      warned = true;
      std::fprintf(stderr, "%s: flight log degraded at t=%.3f s (%s tier): %s; the loop goes on, losses are counted\n",
                   opt.program.c_str(), now_t, tr.prefix, why);
    }
  }

  /// Evicts the oldest file (unpinned first unless `pinned_ok`); false when there is none.
  bool EvictOne(bool pinned_ok) {
    int victim = -1;
    for (int pass = 0; pass < (pinned_ok ? 2 : 1) && victim < 0; ++pass)
      for (std::size_t i = 0; i < ledger.size(); ++i) {
        const File& f = ledger[i];
        if (f.pinned != (pass == 1)) continue;
        if (victim < 0 || f.mtime < ledger[static_cast<std::size_t>(victim)].mtime) victim = static_cast<int>(i);
      }
    if (victim < 0) return false;
    const File f = ledger[static_cast<std::size_t>(victim)];
    ledger.erase(ledger.begin() + victim);
    ::unlink(f.path.c_str());
    used -= std::min(used, f.bytes);
    free_est = free_est == ~std::uint64_t{0} ? free_est : free_est + f.bytes;
    ++c->files_evicted;
    c->bytes_evicted += f.bytes;
    if (!f.ours) {  // a previous run whose last segment went: its directory goes too
      const fs::path dir = fs::path(f.path).parent_path();
      bool any = false;
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.path().extension() == ".sfl") any = true;
      if (!any && dir.string() != run_dir && RunNumber(dir.filename().string()) >= 0) {
        fs::remove_all(dir, ec);
        ++c->runs_evicted;
      }
    }
    return true;
  }

  /// Room for `n` more bytes within the budget and above the free-space floor. False: drop the block.
  bool MakeRoom(Tier& tr, std::uint64_t n, std::uint32_t records) {
    while (used + n > opt.budget_bytes)
      if (!EvictOne(true)) {
        ++c->budget_drops;
        Lose(tr, records, "log budget exhausted (nothing left to evict)");
        return false;
      }
    while (Free() < n + opt.min_free_bytes)
      if (!EvictOne(false)) {
        ++c->disk_low_drops;
        Lose(tr, records, "free space below the floor (--log-min-free-mb)");
        return false;
      }
    return true;
  }

  bool WriteAll(int fd, const std::uint8_t* p, std::size_t n) {
    while (n > 0) {
      const ssize_t w = ::write(fd, p, n);
      if (w < 0) {
        if (errno == EINTR) continue;
        return false;
      }
      if (w == 0) {
        errno = ENOSPC;
        return false;
      }
      p += w;
      n -= static_cast<std::size_t>(w);
    }
    return true;
  }

  /// Writes `block` to the tier's open file; on failure truncates the torn bytes away and counts the loss.
  bool Write(Tier& tr, std::uint32_t records) {
    if (tr.fd < 0) return false;
    if (!MakeRoom(tr, block.size(), records)) return false;
    if (!WriteAll(tr.fd, block.data(), block.size())) {
      const int err = errno;
      if (::ftruncate(tr.fd, static_cast<off_t>(tr.bytes)) != 0) {
        // The torn block stays; readers skip it by its CRC.
      }
      (void)::lseek(tr.fd, static_cast<off_t>(tr.bytes), SEEK_SET);
      ++c->write_errors;
      tr.retry_after = now_t + 1.0;
      Lose(tr, records, std::strerror(err));
      if (tr.index == 1 && !c->full_tier_off) {  // the full-rate tier is the first thing to give up
        c->full_tier_off = true;
        tr.enabled = false;
        CloseFile(tr, nullptr);
      }
      return false;
    }
    tr.bytes += block.size();
    used += block.size();
    free_written += block.size();
    tr.dirty = true;
    ++c->blocks_written;
    c->bytes_written += block.size();
    c->records_written += records;
    return true;
  }

  std::string SegmentPath(const Tier& tr, std::uint64_t index, bool pinned) const {
    char name[48];
    std::snprintf(name, sizeof name, "%s-%06llu.sfl", pinned ? "fault" : tr.prefix,
                  static_cast<unsigned long long>(index));
    return run_dir + "/" + name;
  }

  bool OpenFile(Tier& tr, double t0) {
    const bool pin = tr.index == 1 && t0 <= pinned_until;
    const std::uint64_t index = tr.next_segment++;
    tr.path = SegmentPath(tr, index, pin);
    tr.pinned = pin;
    tr.fd = ::open(tr.path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (tr.fd < 0) {
      ++c->write_errors;
      c->last_error = std::string("cannot create ") + tr.path + ": " + std::strerror(errno);
      tr.retry_after = now_t + 1.0;
      return false;
    }
    ++c->segments;
    tr.seq = 0;
    tr.bytes = 0;
    tr.t0 = tr.t1 = t0;
    flog::Schema s = schema;
    s.SetInfo("tier", tr.index == 0 ? "log" : "full");
    s.SetInfo("segment", std::to_string(index));
    s.SetInfo("segment_start_s", std::to_string(t0));
    flog::BlockEncoder::Text(flog::BlockType::kHeader, s.Encode(), tr.seq++, &block);
    if (!Write(tr, 0)) {
      CloseFile(tr, nullptr);
      return false;
    }
    return true;
  }

  void CloseFile(Tier& tr, const char* end_text) {
    if (tr.fd < 0) return;
    if (end_text != nullptr) {
      flog::BlockEncoder::Text(flog::BlockType::kEnd, end_text, tr.seq++, &block);
      if (!WriteAll(tr.fd, block.data(), block.size())) {
        (void)::ftruncate(tr.fd, static_cast<off_t>(tr.bytes));
      } else {
        tr.bytes += block.size();
        used += block.size();
      }
    }
    if (!opt.lockstep && opt.fsync_s > 0.0) (void)::fdatasync(tr.fd);  // a closed segment is on the disk
    ::close(tr.fd);
    tr.fd = -1;
    File f;
    f.path = tr.path;
    f.bytes = tr.bytes;
    f.mtime = MtimeOf(tr.path);
    f.pinned = tr.pinned;
    f.ours = true;
    f.tier = tr.index;
    f.t0 = tr.t0;
    f.t1 = tr.t1;
    if (tr.bytes == 0) {
      ::unlink(tr.path.c_str());
    } else {
      ledger.push_back(f);  // already in `used`
    }
  }

  /// The full tier's ring: unpinned segments that ended before the pre-fault window go.
  void Recycle() {
    for (std::size_t i = 0; i < ledger.size();) {
      File& f = ledger[i];
      if (f.ours && f.tier == 1 && !f.pinned && f.t1 < now_t - opt.fault_pre_s) {
        ::unlink(f.path.c_str());
        used -= std::min(used, f.bytes);
        ++c->full_recycled;
        ledger.erase(ledger.begin() + static_cast<long>(i));
      } else {
        ++i;
      }
    }
  }

  void Pin(double from_t) {
    auto rename_pinned = [&](std::string* path) {
      const fs::path p(*path);
      std::string name = p.filename().string();
      if (name.rfind("full-", 0) != 0) return;
      const std::string to = (p.parent_path() / ("fault-" + name.substr(5))).string();
      if (std::rename(path->c_str(), to.c_str()) == 0) *path = to;
    };
    for (File& f : ledger)
      if (f.ours && f.tier == 1 && !f.pinned && f.t1 >= from_t) {
        rename_pinned(&f.path);
        f.pinned = true;
      }
    Tier& tr = tiers[1];
    if (tr.fd >= 0 && !tr.pinned) {
      rename_pinned(&tr.path);
      tr.pinned = true;
    }
  }

  void Flush(Tier& tr, Pending& p) {
    if (p.count == 0) return;
    const std::uint32_t n = p.count;
    p.count = 0;
    p.first_wall = -1.0;
    if (!tr.enabled) return;
    if (now_t < tr.retry_after) {  // backing off after a failure: counted, not tried
      Lose(tr, n, nullptr);
      p.buf.clear();
      return;
    }
    if (tr.fd >= 0) {  // rotation
      const bool by_size = tr.index == 0 && tr.bytes + p.buf.size() > segment_bytes && tr.seq > 1;
      const bool by_time = tr.index == 1 && p.first_t - tr.t0 >= opt.full_segment_s;
      if (by_size || by_time) {
        CloseFile(tr, "rotated");
        if (tr.index == 1) Recycle();
      }
    }
    if (tr.fd < 0 && !OpenFile(tr, p.first_t)) {
      Lose(tr, n, c->last_error.empty() ? "cannot open a segment" : c->last_error.c_str());
      p.buf.clear();
      return;
    }
    enc.Data(p.id, p.buf.data(), p.size, n, tr.seq, p.first_cycle, &block);
    p.buf.clear();  // the block holds the records now (an event appended below starts a new batch)
    const bool was_degraded_retry = c->degraded && tr.retry_after > -1e299;
    if (Write(tr, n)) {
      ++tr.seq;
      tr.t1 = std::max(tr.t1, now_t);
      if (was_degraded_retry) {
        tr.retry_after = -1e300;
        EventRecord e;
        e.cycle = static_cast<std::uint64_t>(std::llround(now_t * opt.rate_hz));
        e.kind = static_cast<std::uint16_t>(EventKind::kLog);
        e.code = static_cast<std::uint16_t>(LogEventCode::kRecovered);
        e.value = static_cast<double>(c->records_lost);
        CopyText(e.text, sizeof e.text, c->last_error);
        Append(tr, Slot(LogStream::kEvents), &e, now_t, false);
      }
    }
  }

  void Append(Tier& tr, std::size_t slot, const void* rec, double t, bool flush_by_time = true) {
    Pending& p = tr.streams[slot];
    if (!tr.enabled || !p.declared) return;
    std::uint64_t cycle;
    std::memcpy(&cycle, rec, 8);
    if (p.count == 0) {
      p.first_cycle = cycle;
      p.first_t = t;
      p.first_wall = now_wall;
    }
    const auto* b = static_cast<const std::uint8_t*>(rec);
    p.buf.insert(p.buf.end(), b, b + p.size);
    ++p.count;
    // Events are written at once (a fault's event must survive the crash that may follow it).
    if (p.buf.size() + p.size > kMaxBlockRaw || (flush_by_time && t - p.first_t >= opt.flush_s) ||
        (flush_by_time && p.id == static_cast<std::uint16_t>(LogStream::kEvents)))
      Flush(tr, p);
  }

  /// Every stream whose oldest pending record is flush_s old in loop time (streams that got no record lately).
  void FlushAged(double t) {
    for (Tier& tr : tiers)
      if (tr.enabled)
        for (Pending& p : tr.streams)
          if (p.count > 0 && t - p.first_t >= opt.flush_s) Flush(tr, p);
  }

  void AppendBoth(std::size_t slot, const void* rec, double t) {
    Append(tiers[0], slot, rec, t);
    if (tiers[1].enabled) Append(tiers[1], slot, rec, t);
  }
};

FlightRecorder::FlightRecorder() : impl_(std::make_unique<Impl>()) {}

FlightRecorder::~FlightRecorder() {
  if (open_) Close("closed (destructor)");
}

void FlightRecorder::Open(const LogOptions& options) {
  // A file-size limit (RLIMIT_FSIZE) must degrade the log, not kill the robot: write() then fails with EFBIG.
  std::signal(SIGXFSZ, SIG_IGN);
  opt_ = options;
  Impl& m = *impl_;
  m.opt = options;
  m.c = &c_;
  std::error_code ec;
  if (!options.run_dir.empty()) {
    run_dir_ = options.run_dir;
    fs::create_directories(run_dir_, ec);
    if (ec) throw core::ConfigError("log: cannot create '" + run_dir_ + "': " + ec.message());
    for (const auto& e : fs::directory_iterator(run_dir_, ec))  // the sim's --out is this run's directory
      if (e.path().extension() == ".sfl") fs::remove(e.path(), ec);
    m.root_dir = run_dir_;
  } else if (!options.root.empty()) {
    run_dir_ = CreateRunDirectory(options.root);
    m.root_dir = options.root;
  } else {
    throw core::ConfigError("log: neither a run directory nor a log root");
  }
  m.run_dir = run_dir_;
  // Previous runs' segments: what the budget covers besides this run.
  if (options.run_dir.empty()) {
    for (const auto& d : fs::directory_iterator(m.root_dir, ec)) {
      if (!d.is_directory(ec) || d.is_symlink(ec) || d.path().string() == run_dir_) continue;
      for (const auto& e : fs::directory_iterator(d.path(), ec)) {
        if (e.path().extension() != ".sfl" || !e.is_regular_file(ec)) continue;
        Impl::File f;
        f.path = e.path().string();
        f.bytes = SizeOf(f.path);
        f.mtime = MtimeOf(f.path);
        f.pinned = e.path().filename().string().rfind("fault-", 0) == 0;
        m.ledger.push_back(f);
        m.used += f.bytes;
      }
    }
  }
  m.schema = MakeLogSchema(options.truth);
  m.divisor = options.log_rate_hz >= options.rate_hz || options.log_rate_hz <= 0.0
                  ? 1
                  : static_cast<std::uint64_t>(std::llround(options.rate_hz / options.log_rate_hz));
  if (m.divisor < 1) m.divisor = 1;
  char buf[64];
  auto info = [&](const char* k, const std::string& v) { m.schema.SetInfo(k, v); };
  info("program", options.program);
  for (const auto& kv : options.info) {
    std::string v = kv.second;
    std::replace(v.begin(), v.end(), '\n', ' ');
    info(Token(kv.first).c_str(), v);
  }
  info("run", fs::path(run_dir_).filename().string());
  info("start_utc", UtcStamp(false));
  std::snprintf(buf, sizeof buf, "%.9g", options.rate_hz);
  info("rate_hz", buf);
  std::snprintf(buf, sizeof buf, "%.9g", options.rate_hz / static_cast<double>(m.divisor));
  info("log_rate_hz", buf);
  info("decimation", std::to_string(m.divisor));
  std::snprintf(buf, sizeof buf, "%.9g %.9g", options.fault_pre_s, options.fault_post_s);
  info("fault_window_s", buf);
  info("budget_bytes", std::to_string(options.budget_bytes));
  std::snprintf(buf, sizeof buf, "%.9g", options.flush_s);
  info("flush_s", buf);
  info("time_mode", options.lockstep ? "lockstep" : "realtime");
  info("byte_order", "little");
  for (int i = 0; i < 2; ++i) {
    Impl::Tier& tr = m.tiers[i];
    tr.index = i;
    tr.prefix = i == 0 ? "log" : "full";
    tr.enabled = i == 0 || (m.divisor > 1 && options.fault_pre_s + options.fault_post_s > 0.0);
    for (const flog::StreamSchema& s : m.schema.streams) {
      Impl::Pending& p = tr.streams[static_cast<std::size_t>(s.id) - 1];
      p.id = s.id;
      p.size = s.record_size;
      p.declared = true;
      if (tr.enabled) p.buf.reserve(kMaxBlockRaw);
    }
  }
  c_.full_tier = m.tiers[1].enabled;
  m.segment_bytes = std::min(options.segment_bytes, std::max<std::uint64_t>(256u << 10, options.budget_bytes / 8));
  m.enc.Reserve(kMaxBlockRaw);
  m.block.reserve(kMaxBlockRaw + 1024);
  // A full disk or an exhausted budget at start-up degrades the log like later on (the robot must still run).
  if (!m.OpenFile(m.tiers[0], 0.0)) m.Lose(m.tiers[0], 0, c_.last_error.c_str());
  open_ = true;
  EventRecord e;
  e.kind = static_cast<std::uint16_t>(EventKind::kRunStart);
  e.value = options.rate_hz;
  e.value2 = static_cast<double>(m.divisor);
  CopyText(e.text, sizeof e.text, options.program);
  AddEvent(e);
}

void FlightRecorder::AddTick(const LogRecord& r) {
  Impl& m = *impl_;
  ++c_.ticks;
  m.now_t = r.state.t;
  const bool decimated = r.state.cycle % m.divisor == 0;
  const double t = r.state.t;
  for (int i = 0; i < 2; ++i) {
    Impl::Tier& tr = m.tiers[i];
    if (!tr.enabled || (i == 0 && !decimated)) continue;
    m.Append(tr, Slot(LogStream::kState), &r.state, t);
    if (r.has_truth) m.Append(tr, Slot(LogStream::kTruth), &r.truth, t);
    m.Append(tr, Slot(LogStream::kJoints), &r.joints, t);
    m.Append(tr, Slot(LogStream::kTiming), &r.timing, t);
    // Obstacles: every logged tick the controller has some, and the logged tick the set empties.
    if (r.obstacles.count > 0 || tr.last_obstacles > 0) m.Append(tr, Slot(LogStream::kObstacles), &r.obstacles, t);
    tr.last_obstacles = r.obstacles.count;
  }
  m.FlushAged(t);
}

void FlightRecorder::AddEvent(const EventRecord& e) {
  Impl& m = *impl_;
  const double t = static_cast<double>(e.cycle) / opt_.rate_hz;
  if (e.kind == static_cast<std::uint16_t>(EventKind::kFault) && m.tiers[1].enabled) {
    const double from = t - opt_.fault_pre_s;
    m.pinned_until = std::max(m.pinned_until, t + opt_.fault_post_s);
    m.Pin(from);
    ++c_.fault_windows;
    m.AppendBoth(Slot(LogStream::kEvents), &e, t);
    EventRecord w;
    w.cycle = e.cycle;
    w.kind = static_cast<std::uint16_t>(EventKind::kLog);
    w.code = static_cast<std::uint16_t>(LogEventCode::kFaultWindow);
    w.value = std::max(0.0, from);
    w.value2 = m.pinned_until;
    m.AppendBoth(Slot(LogStream::kEvents), &w, t);
    return;
  }
  m.AppendBoth(Slot(LogStream::kEvents), &e, t);
}

void FlightRecorder::AddPlan(const PlanRecord& p) {
  impl_->AppendBoth(Slot(LogStream::kPlan), &p, static_cast<double>(p.cycle) / opt_.rate_hz);
}

void FlightRecorder::AddOperator(const OperatorRecord& o) {
  impl_->AppendBoth(Slot(LogStream::kOperator), &o, static_cast<double>(o.cycle) / opt_.rate_hz);
}

void FlightRecorder::Poll(double wall_s) {
  Impl& m = *impl_;
  m.now_wall = wall_s;
  if (c_.ring_drops > m.last_ring_drops) {
    m.last_ring_drops = c_.ring_drops;
    EventRecord e;
    e.cycle = static_cast<std::uint64_t>(std::llround(m.now_t * opt_.rate_hz));
    e.kind = static_cast<std::uint16_t>(EventKind::kRingDrops);
    e.value = static_cast<double>(c_.ring_drops);
    AddEvent(e);
  }
  if (opt_.lockstep) return;
  for (Impl::Tier& tr : m.tiers) {
    if (!tr.enabled) continue;
    for (Impl::Pending& p : tr.streams)
      if (p.count > 0 && p.first_wall >= 0.0 && wall_s - p.first_wall >= opt_.flush_s) m.Flush(tr, p);
    if (opt_.fsync_s > 0.0 && tr.fd >= 0 && tr.dirty && wall_s - tr.last_sync_wall >= opt_.fsync_s) {
      (void)::fdatasync(tr.fd);
      tr.last_sync_wall = wall_s;
      tr.dirty = false;
    }
  }
}

void FlightRecorder::Close(const std::string& end_text) {
  if (!open_) return;
  Impl& m = *impl_;
  EventRecord e;
  e.cycle = static_cast<std::uint64_t>(std::llround(m.now_t * opt_.rate_hz));
  e.kind = static_cast<std::uint16_t>(EventKind::kRunEnd);
  e.value = static_cast<double>(c_.records_lost);
  CopyText(e.text, sizeof e.text, end_text);
  AddEvent(e);
  for (Impl::Tier& tr : m.tiers) {
    for (Impl::Pending& p : tr.streams) m.Flush(tr, p);
    m.CloseFile(tr, end_text.c_str());
  }
  c_.bytes_on_disk = 0;
  c_.root_bytes = 0;
  for (const Impl::File& f : m.ledger) {
    if (f.ours) c_.bytes_on_disk += f.bytes;
    c_.root_bytes += f.bytes;
  }
  open_ = false;
}

}  // namespace strider::firmware
