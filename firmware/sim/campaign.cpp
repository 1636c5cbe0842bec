// SPDX-License-Identifier: MIT
#include "firmware/sim/campaign.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "control/core/status.hpp"
#include "firmware/loaders/yaml_fields.hpp"
#include "firmware/runtime/json_writer.hpp"

extern char** environ;

namespace strider::firmware {
namespace {

namespace fs = std::filesystem;
using config::YamlMap;

// Portable seeded generator (SplitMix64): the same campaign file gives the same runs on every machine.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed) {}
  std::uint64_t Next() {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double Uniform(const Range& r) { return r.lo + (r.hi - r.lo) * (static_cast<double>(Next() >> 11) * 0x1.0p-53); }
  bool Coin() { return (Next() >> 63) != 0; }

 private:
  std::uint64_t s_;
};

Range ReadRange(YamlMap& m, const std::string& key, double min, double max, const char* unit, Range fallback) {
  if (!m.Has(key)) {
    m.Double(key, min, max, unit, 0.0);  // known key
    return fallback;
  }
  Range r;
  try {
    const double v = m.Double(key, min, max, unit);
    return Range{v, v};
  } catch (const core::ConfigError&) {
  }
  const auto v = m.Doubles(key, 2, min, max, unit);
  r.lo = v[0];
  r.hi = v[1];
  if (r.lo > r.hi) throw core::ConfigError(m.Where(key) + ": the range [lo, hi] must have lo <= hi");
  return r;
}

std::uint64_t RunSeed(std::uint64_t seed, int i) { return Rng(seed * 1000003ULL + static_cast<std::uint64_t>(i)).Next() & 0xffffffffULL; }

// Reads one top-level scalar of a summary.json written by JsonWriter ("key": value).
std::string SummaryValue(const std::string& json, const std::string& key) {
  const std::string needle = "\"" + key + "\": ";
  const auto p = json.find(needle);
  if (p == std::string::npos) return "";
  const auto b = p + needle.size();
  const auto e = json.find_first_of(",\n}", b);
  return json.substr(b, e - b);
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct RunOutcome {
  bool finished = false;  // summary.json exists
  bool fell = true;
  int collisions = 0;
  bool goal = false;
  std::string summary;    // raw JSON ("null" when missing)
};

RunOutcome ReadOutcome(const std::string& dir) {
  RunOutcome o;
  o.summary = ReadFile(dir + "/summary.json");
  if (o.summary.empty()) {
    o.summary = "null";
    return o;
  }
  o.finished = true;
  o.fell = SummaryValue(o.summary, "fell") != "false";
  const std::string c = SummaryValue(o.summary, "collisions");
  o.collisions = c.empty() ? 1 : std::atoi(c.c_str());
  o.goal = SummaryValue(o.summary, "goal_reached") == "true";
  while (!o.summary.empty() && (o.summary.back() == '\n' || o.summary.back() == ' ')) o.summary.pop_back();
  return o;
}

/// Child processes: at most `jobs` at once.
class ProcessPool {
 public:
  explicit ProcessPool(int jobs) : jobs_(jobs) {}
  /// Starts `argv` (blocks while the pool is full). Returns false when the process cannot be started.
  bool Start(const std::vector<std::string>& argv, int tag) {
    while (static_cast<int>(running_.size()) >= jobs_) WaitOne();
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    // A failed spawn (e.g. the executable is being relinked, or the process table is full) is retried for 10 s
    // before the campaign gives up, so one bad moment does not lose the runs done so far.
    for (int attempt = 0; attempt < 10; ++attempt) {
      pid_t pid = 0;
      const int err = posix_spawn(&pid, args[0], nullptr, nullptr, args.data(), environ);
      if (err == 0) {
        running_[pid] = tag;
        return true;
      }
      std::fprintf(stderr, "campaign: cannot start %s (%s); retrying in 1 s\n", args[0], std::strerror(err));
      std::this_thread::sleep_for(std::chrono::seconds(1));
    }
    return false;
  }
  /// Waits for one child; returns its tag (-1 when none is running).
  int WaitOne() {
    if (running_.empty()) return -1;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    const auto it = running_.find(pid);
    if (it == running_.end()) return -1;
    const int tag = it->second;
    running_.erase(it);
    done_.push_back(tag);
    return tag;
  }
  bool busy() const { return !running_.empty(); }
  std::deque<int>& done() { return done_; }

 private:
  int jobs_;
  std::map<pid_t, int> running_;
  std::deque<int> done_;
};

class Progress {
 public:
  Progress(int total, bool quiet) : total_(total), quiet_(quiet), t0_(std::chrono::steady_clock::now()) {}
  void Update(int done, int ok, const char* what) {
    if (quiet_) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double eta = done > 0 ? el / done * (total_ - done) : 0.0;
    std::printf("campaign: %d/%d %s done, %d succeeded (%.1f %%), elapsed %dm%02ds, ETA %dm%02ds\n", done, total_,
                what, ok, done > 0 ? 100.0 * ok / done : 0.0, static_cast<int>(el) / 60, static_cast<int>(el) % 60,
                static_cast<int>(eta) / 60, static_cast<int>(eta) % 60);
    std::fflush(stdout);
  }

 private:
  int total_;
  bool quiet_;
  std::chrono::steady_clock::time_point t0_;
};

int Jobs(const CampaignSpec& s) {
  if (s.jobs > 0) return s.jobs;
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

std::vector<std::string> SimArgs(const CampaignSpec& spec, const std::string& exe, const std::string& dir,
                                 std::uint64_t seed) {
  std::vector<std::string> a = {exe, "--scenario", dir + "/scenario.yaml", "--out", dir, "--seed", std::to_string(seed),
                                "--quiet"};
  if (!spec.config.empty()) a.insert(a.end(), {"--config", spec.config});
  return a;
}

void WriteFailure(const CampaignSpec& spec, const std::string& out, int index, const std::string& run_dir,
                  std::uint64_t seed) {
  fs::create_directories(out + "/failures");
  fs::copy_file(run_dir + "/scenario.yaml", out + "/failures/" + std::to_string(index) + ".yaml",
                fs::copy_options::overwrite_existing);
  std::ofstream(out + "/failures/" + std::to_string(index) + ".cmd")
      << "strider-sim --scenario failures/" << index << ".yaml --seed " << seed
      << (spec.config.empty() ? "" : " --config '" + spec.config + "'") << " --out rerun_" << index << "\n";
}

// ---- Obstacle campaign -----------------------------------------------------------------------------------------

int RunObstacles(const CampaignSpec& spec, const std::string& exe, const std::string& out, bool quiet) {
  const int n = spec.obstacles.runs;
  std::vector<Scenario> scenarios(static_cast<std::size_t>(n));
  std::vector<std::uint64_t> seeds(static_cast<std::size_t>(n));
  ProcessPool pool(Jobs(spec));
  Progress progress(n, quiet);
  std::vector<RunOutcome> outcome(static_cast<std::size_t>(n));
  int done = 0, ok = 0;
  auto collect = [&](int tag) {
    const std::string dir = out + "/runs/" + std::to_string(tag);
    RunOutcome o = ReadOutcome(dir);
    const bool success = o.finished && !o.fell && o.collisions == 0 && (!spec.base.goal_x_m || o.goal);
    if (success) ++ok;
    else WriteFailure(spec, out, tag, dir, seeds[static_cast<std::size_t>(tag)]);
    outcome[static_cast<std::size_t>(tag)] = std::move(o);
    progress.Update(++done, ok, "runs");
  };
  for (int i = 0; i < n; ++i) {
    scenarios[static_cast<std::size_t>(i)] = GenerateObstacleRun(spec, i);
    seeds[static_cast<std::size_t>(i)] = RunSeed(spec.seed, i);
    const std::string dir = out + "/runs/" + std::to_string(i);
    fs::create_directories(dir);
    std::ofstream(dir + "/scenario.yaml") << ScenarioToYaml(scenarios[static_cast<std::size_t>(i)]);
    if (!pool.Start(SimArgs(spec, exe, dir, seeds[static_cast<std::size_t>(i)]), i)) {
      std::fprintf(stderr, "campaign: cannot start %s; stopped (the finished runs are in %s/runs)\n", exe.c_str(),
                   out.c_str());
      while (pool.busy()) pool.WaitOne();
      return 1;
    }
    while (!pool.done().empty()) {
      collect(pool.done().front());
      pool.done().pop_front();
    }
  }
  while (pool.busy()) pool.WaitOne();
  while (!pool.done().empty()) {
    collect(pool.done().front());
    pool.done().pop_front();
  }

  JsonWriter j;
  j.BeginObject().String("name", spec.name).String("kind", spec.kind).Integer("seed", static_cast<long long>(spec.seed));
  j.String("config", spec.config);
  j.BeginArray("runs");
  for (int i = 0; i < n; ++i) {
    const Scenario& s = scenarios[static_cast<std::size_t>(i)];
    const RunOutcome& o = outcome[static_cast<std::size_t>(i)];
    j.BeginObject().Integer("index", i).Integer("seed", static_cast<long long>(seeds[static_cast<std::size_t>(i)]));
    j.BeginArray("obstacles");
    for (const auto& ob : s.obstacles) {
      const double dist = (ob.stop_xyz - ob.start_xyz).norm();
      j.BeginObject()
          .Number("radius_m", ob.size.x())
          .Number("entry_time_s", ob.move_start_s)
          .Number("speed_mps", ob.move_duration_s > 0 ? dist / ob.move_duration_s : 0.0)
          .Numbers("start_xyz", {ob.start_xyz.x(), ob.start_xyz.y(), ob.start_xyz.z()})
          .Numbers("stop_xyz", {ob.stop_xyz.x(), ob.stop_xyz.y(), ob.stop_xyz.z()})
          .EndObject();
    }
    j.EndArray();
    const bool success = o.finished && !o.fell && o.collisions == 0 && (!spec.base.goal_x_m || o.goal);
    j.Bool("success", success).Raw("summary", o.summary).EndObject();
  }
  j.EndArray();
  j.BeginObject("totals").Integer("runs", n).Integer("successes", ok).Number("success_rate", n > 0 ? 1.0 * ok / n : 0.0);
  j.BeginArray("failed_runs");
  for (int i = 0; i < n; ++i) {
    const RunOutcome& o = outcome[static_cast<std::size_t>(i)];
    if (!(o.finished && !o.fell && o.collisions == 0 && (!spec.base.goal_x_m || o.goal))) j.Integer(nullptr, i);
  }
  j.EndArray().EndObject().EndObject();
  std::ofstream(out + "/campaign.json") << j.str() << "\n";
  if (!quiet) std::printf("campaign: %s: %d/%d runs succeeded (%.1f %%); %s/campaign.json\n", spec.name.c_str(), ok, n,
                          n > 0 ? 100.0 * ok / n : 0.0, out.c_str());
  return 0;
}

// ---- Push-recovery map -----------------------------------------------------------------------------------------

struct Cell {
  int phase = 0, direction = 0;
  double lo = 0.0, hi = 0.0;  // survived lo, fell at hi (hi unknown until tested)
  bool hi_tested = false;
  bool done = false;
  int probes = 0;
  double probe = 0.0;  // impulse under test
};

Scenario PushRun(const CampaignSpec& spec, const Cell& c, double impulse_ns, double* push_time) {
  Scenario s = spec.base;
  const PushCampaign& p = spec.push;
  const double step = s.walk.step_time_s;
  // Gait cycle = two steps (left then right); phase 0 is the start of step `first_push_step`.
  const double t0 = s.walk.start_s + (p.first_push_step - 1) * step;
  const double t = t0 + 2.0 * step * c.phase / p.phases;
  const double a = s.walk.heading_rad + 2.0 * M_PI * c.direction / p.directions;
  const double f = impulse_ns / p.duration_s;
  s.pushes = {PushSpec{t, core::Vec3(f * std::cos(a), f * std::sin(a), 0.0), p.duration_s}};
  s.duration_s = std::min(s.duration_s, t + p.duration_s + p.settle_s);
  s.goal_x_m.reset();
  s.name = spec.name + "_p" + std::to_string(c.phase) + "_d" + std::to_string(c.direction);
  *push_time = t;
  return s;
}

int RunPushMap(const CampaignSpec& spec, const std::string& exe, const std::string& out, bool quiet) {
  const PushCampaign& p = spec.push;
  std::vector<Cell> cells;
  for (int ph = 0; ph < p.phases; ++ph)
    for (int d = 0; d < p.directions; ++d) cells.push_back(Cell{ph, d, p.impulse_ns.lo, p.impulse_ns.hi});
  if (p.max_cells > 0 && static_cast<int>(cells.size()) > p.max_cells) cells.resize(static_cast<std::size_t>(p.max_cells));
  const int n = static_cast<int>(cells.size());
  ProcessPool pool(Jobs(spec));
  Progress progress(n, quiet);
  std::vector<bool> busy(static_cast<std::size_t>(n), false);
  int cells_done = 0, probe_counter = 0;
  std::map<int, int> probe_cell;  // probe tag -> cell
  std::map<int, std::string> probe_dir;
  const std::uint64_t seed = RunSeed(spec.seed, 0);
  auto next_probe = [&](Cell& c) {
    c.probe = !c.hi_tested ? c.hi : 0.5 * (c.lo + c.hi);
  };
  for (auto& c : cells) next_probe(c);
  auto finish_probe = [&](int tag) {
    Cell& c = cells[static_cast<std::size_t>(probe_cell[tag])];
    busy[static_cast<std::size_t>(probe_cell[tag])] = false;
    const RunOutcome o = ReadOutcome(probe_dir[tag]);
    const bool survived = o.finished && !o.fell;
    ++c.probes;
    if (!c.hi_tested) {
      c.hi_tested = true;
      if (survived) {
        c.lo = c.hi;  // survives the whole range
        c.done = true;
      }
    } else if (survived) {
      c.lo = c.probe;
    } else {
      c.hi = c.probe;
    }
    if (!c.done && c.hi - c.lo <= p.tolerance_ns) c.done = true;
    if (c.done) {
      ++cells_done;
      progress.Update(cells_done, cells_done, "cells");
    }
    else next_probe(c);
  };
  while (cells_done < n) {
    bool started = false;
    for (int k = 0; k < n; ++k) {
      Cell& c = cells[static_cast<std::size_t>(k)];
      if (c.done || busy[static_cast<std::size_t>(k)]) continue;
      double t = 0.0;
      const Scenario s = PushRun(spec, c, c.probe, &t);
      const int tag = probe_counter++;
      const std::string dir = out + "/runs/" + std::to_string(tag);
      fs::create_directories(dir);
      std::ofstream(dir + "/scenario.yaml") << ScenarioToYaml(s);
      probe_cell[tag] = k;
      probe_dir[tag] = dir;
      busy[static_cast<std::size_t>(k)] = true;
      if (!pool.Start(SimArgs(spec, exe, dir, seed), tag)) {
        std::fprintf(stderr, "campaign: cannot start %s; stopped (the finished runs are in %s/runs)\n", exe.c_str(),
                     out.c_str());
        while (pool.busy()) pool.WaitOne();
        return 1;
      }
      started = true;
      while (!pool.done().empty()) {
        finish_probe(pool.done().front());
        pool.done().pop_front();
      }
    }
    if (!started) pool.WaitOne();
    while (!pool.done().empty()) {
      finish_probe(pool.done().front());
      pool.done().pop_front();
    }
  }

  JsonWriter j;
  j.BeginObject().String("name", spec.name).String("kind", spec.kind).Integer("seed", static_cast<long long>(spec.seed));
  j.String("config", spec.config);
  j.Number("push_duration_s", p.duration_s).Number("tolerance_ns", p.tolerance_ns);
  j.Numbers("impulse_range_ns", {p.impulse_ns.lo, p.impulse_ns.hi});
  j.BeginArray("cells");
  double paper_forward_min = std::numeric_limits<double>::infinity();
  for (const Cell& c : cells) {
    double t = 0.0;
    (void)PushRun(spec, c, 0.0, &t);
    j.BeginObject()
        .Integer("phase", c.phase)
        .Number("phase_fraction", static_cast<double>(c.phase) / p.phases)
        .Integer("direction", c.direction)
        .Number("direction_deg", 360.0 * c.direction / p.directions)
        .Number("push_time_s", t)
        .Number("max_survived_impulse_ns", c.lo)
        .Bool("survived_whole_range", c.lo >= p.impulse_ns.hi)
        .Integer("probes", c.probes)
        .EndObject();
    if (c.direction == 0) paper_forward_min = std::min(paper_forward_min, c.lo);
  }
  j.EndArray();
  // The paper's pushes: 2.5 m_r = 97.5 N for 0.1 s = 9.75 N s, forward.
  j.BeginObject("paper_push")
      .Number("impulse_ns", 9.75)
      .Number("min_forward_survived_ns", paper_forward_min)
      .Bool("inside_survived_region", paper_forward_min >= 9.75)
      .EndObject();
  j.Integer("probes", probe_counter).EndObject();
  std::ofstream(out + "/campaign.json") << j.str() << "\n";
  if (!quiet)
    std::printf("campaign: %s: %d cells, %d runs; forward push survived up to %.2f N s in every phase tested "
                "(paper: 9.75 N s); %s/campaign.json\n",
                spec.name.c_str(), n, probe_counter, paper_forward_min, out.c_str());
  return 0;
}

}  // namespace

CampaignSpec LoadCampaign(const std::string& path) {
  auto top = YamlMap::LoadFile(path);
  CampaignSpec s;
  s.name = top.String("name");
  s.kind = top.Choice("kind", {"obstacles", "push_map"});
  s.seed = static_cast<std::uint64_t>(top.Int("seed", 0, 2147483647, 1));
  s.jobs = top.Int("jobs", 0, 256, 0);
  const std::string base = top.String("base");
  s.base = LoadScenario(base.find('/') == std::string::npos && base.find(".yaml") == std::string::npos
                            ? base
                            : (fs::path(path).parent_path() / base).string());
  if (!s.base.walk.enabled) throw core::ConfigError(top.Where("base") + ": the base scenario must walk");
  s.base.duration_s = top.Double("duration_s", 1.0, 600.0, "s", s.base.duration_s);
  s.base.pushes.clear();
  s.base.obstacles.clear();
  if (s.kind == "obstacles") {
    auto o = top.Map("obstacles");
    auto& c = s.obstacles;
    c.runs = o.Int("runs", 1, 100000);
    c.count = ReadRange(o, "count", 1, core::kMaxObstacles, "", c.count);
    c.radius_m = ReadRange(o, "radius_m", 0.05, 1.0, "m", c.radius_m);
    c.entry_time_s = ReadRange(o, "entry_time_s", 0.0, 600.0, "s", c.entry_time_s);
    c.speed_mps = ReadRange(o, "speed_mps", 0.01, 5.0, "m/s", c.speed_mps);
    c.stop_x_m = ReadRange(o, "stop_x_m", -100.0, 100.0, "m", c.stop_x_m);
    c.stop_offset_m = ReadRange(o, "stop_offset_m", -2.0, 2.0, "m", c.stop_offset_m);
    c.start_distance_m = ReadRange(o, "start_distance_m", 0.5, 20.0, "m", c.start_distance_m);
    o.Finish();
    top.OptionalMap("push");
  } else {
    auto p = top.Map("push");
    auto& c = s.push;
    c.phases = p.Int("phases", 1, 64, c.phases);
    c.directions = p.Int("directions", 1, 64, c.directions);
    c.duration_s = p.Double("duration_s", 0.01, 2.0, "s", c.duration_s);
    c.impulse_ns = ReadRange(p, "impulse_ns", 0.0, 500.0, "N s", c.impulse_ns);
    c.tolerance_ns = p.Double("tolerance_ns", 0.01, 100.0, "N s", c.tolerance_ns);
    c.first_push_step = p.Int("first_push_step", 1, 100, c.first_push_step);
    c.settle_s = p.Double("settle_s", 0.5, 60.0, "s", c.settle_s);
    c.max_cells = p.Int("max_cells", 0, 4096, 0);
    p.Finish();
    top.OptionalMap("obstacles");
    if (c.first_push_step + 2 > s.base.walk.steps)
      throw core::ConfigError(top.Where("push") + ".first_push_step must leave at least two steps of the base walk");
  }
  top.Finish();
  return s;
}

Scenario GenerateObstacleRun(const CampaignSpec& spec, int i) {
  Rng rng(spec.seed * 0x100000001B3ULL + static_cast<std::uint64_t>(i) * 7919ULL + 17ULL);
  const ObstacleCampaign& c = spec.obstacles;
  Scenario s = spec.base;
  s.name = spec.name + "_" + std::to_string(i);
  const int count = static_cast<int>(std::lround(rng.Uniform(c.count)));
  const double h = s.walk.heading_rad;
  const core::Vec3 fwd(std::cos(h), std::sin(h), 0.0), left(-std::sin(h), std::cos(h), 0.0);
  double prev_x = -1e9, prev_r = 0.0;
  for (int k = 0; k < count; ++k) {
    ObstacleSpec ob;
    ob.shape = core::ShapeType::kSphere;
    const double r = rng.Uniform(c.radius_m);
    ob.size = core::Vec3(r, 0, 0);
    double x = rng.Uniform(c.stop_x_m);
    if (std::abs(x - prev_x) < r + prev_r + 0.1) x = prev_x + (r + prev_r + 0.1);  // spheres do not overlap
    const double off = rng.Uniform(c.stop_offset_m);
    const double side = rng.Coin() ? 1.0 : -1.0;
    const double dist = rng.Uniform(c.start_distance_m);
    const double drift = 0.5 * (rng.Uniform(Range{-1.0, 1.0}));  // a slanted approach
    ob.stop_xyz = x * fwd + off * left + core::Vec3(0, 0, r);
    ob.start_xyz = (x + drift) * fwd + side * dist * left + core::Vec3(0, 0, r);
    ob.move_start_s = rng.Uniform(c.entry_time_s);
    ob.move_duration_s = (ob.stop_xyz - ob.start_xyz).norm() / rng.Uniform(c.speed_mps);
    s.obstacles.push_back(ob);
    prev_x = x;
    prev_r = r;
  }
  return s;
}

int RunCampaign(const CampaignSpec& spec, const std::string& sim_exe, const std::string& out_dir, bool quiet) {
  fs::create_directories(out_dir);
  if (!quiet)
    std::printf("campaign: %s (%s), %d parallel runs, output in %s\n", spec.name.c_str(), spec.kind.c_str(),
                Jobs(spec), out_dir.c_str());
  return spec.kind == "obstacles" ? RunObstacles(spec, sim_exe, out_dir, quiet) : RunPushMap(spec, sim_exe, out_dir, quiet);
}

}  // namespace strider::firmware
