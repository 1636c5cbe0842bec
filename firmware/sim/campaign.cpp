// SPDX-License-Identifier: MIT
#include "firmware/sim/campaign.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "control/core/status.hpp"
#include "firmware/loaders/cli.hpp"
#include "firmware/loaders/data_dir.hpp"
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

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ---- JSON text blocks -------------------------------------------------------------------------------------------
// campaign.json is assembled from text blocks so that merging shard outputs reproduces an unsharded campaign's file
// exactly: every run (cell) object is rendered once, at its final indentation, and a merge copies it verbatim. The
// span scanner below reads back what JsonWriter wrote (any valid JSON): members of an object, elements of an array.

using Members = std::vector<std::pair<std::string, std::string>>;  // key, raw value text

std::size_t SkipWs(const std::string& s, std::size_t p) {
  while (p < s.size() && std::isspace(static_cast<unsigned char>(s[p])) != 0) ++p;
  return p;
}

/// One past the end of the JSON value that starts at p. @throws core::ConfigError
std::size_t ValueEnd(const std::string& s, std::size_t p, const std::string& where) {
  if (p >= s.size()) throw core::ConfigError(where + ": truncated JSON");
  const char c = s[p];
  if (c == '"') {
    for (++p; p < s.size(); ++p) {
      if (s[p] == '\\') ++p;
      else if (s[p] == '"') return p + 1;
    }
    throw core::ConfigError(where + ": unterminated JSON string");
  }
  if (c == '{' || c == '[') {
    int depth = 0;
    for (; p < s.size(); ++p) {
      const char d = s[p];
      if (d == '"') {
        p = ValueEnd(s, p, where) - 1;
      } else if (d == '{' || d == '[') {
        ++depth;
      } else if (d == '}' || d == ']') {
        if (--depth == 0) return p + 1;
      }
    }
    throw core::ConfigError(where + ": unbalanced JSON brackets");
  }
  const std::size_t b = p;
  while (p < s.size() && s[p] != ',' && s[p] != '}' && s[p] != ']' && std::isspace(static_cast<unsigned char>(s[p])) == 0)
    ++p;
  if (p == b) throw core::ConfigError(where + ": expected a JSON value");
  return p;
}

Members ObjectMembers(const std::string& obj, const std::string& where) {
  Members m;
  std::size_t p = SkipWs(obj, 0);
  if (p >= obj.size() || obj[p] != '{') throw core::ConfigError(where + ": expected a JSON object");
  p = SkipWs(obj, p + 1);
  if (p < obj.size() && obj[p] == '}') return m;
  for (;;) {
    if (p >= obj.size() || obj[p] != '"') throw core::ConfigError(where + ": expected a JSON key");
    const std::size_t ke = ValueEnd(obj, p, where);
    std::string key = obj.substr(p + 1, ke - p - 2);
    p = SkipWs(obj, ke);
    if (p >= obj.size() || obj[p] != ':') throw core::ConfigError(where + ": expected ':' after \"" + key + "\"");
    p = SkipWs(obj, p + 1);
    const std::size_t ve = ValueEnd(obj, p, where);
    m.emplace_back(std::move(key), obj.substr(p, ve - p));
    p = SkipWs(obj, ve);
    if (p < obj.size() && obj[p] == ',') {
      p = SkipWs(obj, p + 1);
      continue;
    }
    if (p < obj.size() && obj[p] == '}') return m;
    throw core::ConfigError(where + ": expected ',' or '}' in a JSON object");
  }
}

std::vector<std::string> ArrayElements(const std::string& arr, const std::string& where) {
  std::vector<std::string> v;
  std::size_t p = SkipWs(arr, 0);
  if (p >= arr.size() || arr[p] != '[') throw core::ConfigError(where + ": expected a JSON array");
  p = SkipWs(arr, p + 1);
  if (p < arr.size() && arr[p] == ']') return v;
  for (;;) {
    const std::size_t e = ValueEnd(arr, p, where);
    v.push_back(arr.substr(p, e - p));
    p = SkipWs(arr, e);
    if (p < arr.size() && arr[p] == ',') {
      p = SkipWs(arr, p + 1);
      continue;
    }
    if (p < arr.size() && arr[p] == ']') return v;
    throw core::ConfigError(where + ": expected ',' or ']' in a JSON array");
  }
}

const std::string* Find(const Members& m, const std::string& key) {
  for (const auto& kv : m)
    if (kv.first == key) return &kv.second;
  return nullptr;
}

const std::string& Need(const Members& m, const std::string& key, const std::string& where) {
  const std::string* v = Find(m, key);
  if (v == nullptr) throw core::ConfigError(where + ": no \"" + key + "\"");
  return *v;
}

/// The text of a JSON string value written by JsonWriter (quotes removed, escapes undone).
std::string Unquote(const std::string& raw) {
  if (raw.size() < 2 || raw.front() != '"') return raw;
  std::string s;
  for (std::size_t i = 1; i + 1 < raw.size(); ++i) {
    if (raw[i] == '\\' && i + 2 < raw.size()) {
      ++i;
      s += raw[i] == 'n' ? '\n' : (raw[i] == 't' ? '\t' : raw[i]);
    } else {
      s += raw[i];
    }
  }
  return s;
}

std::string JStr(const std::string& v) {
  JsonWriter w;
  w.String(nullptr, v);
  return w.str();
}
std::string JNum(double v) {
  JsonWriter w;
  w.Number(nullptr, v);
  return w.str();
}
std::string JInt(long long v) { return std::to_string(v); }

/// Shifts every line after the first by n spaces (a block rendered at depth 0 placed at depth n/2).
std::string Indent(const std::string& s, int n) {
  std::string o;
  o.reserve(s.size() + s.size() / 16);
  for (const char c : s) {
    o += c;
    if (c == '\n') o.append(static_cast<std::size_t>(n), ' ');
  }
  return o;
}

/// A top-level object from (key, raw value at depth 1).
std::string WriteDoc(const Members& m) {
  std::string s = "{";
  for (std::size_t i = 0; i < m.size(); ++i) {
    s += i == 0 ? "\n  \"" : ",\n  \"";
    s += m[i].first + "\": " + m[i].second;
  }
  return s + "\n}\n";
}

std::string ArrayOf(const std::vector<std::string>& blocks) {  // blocks already at depth 2
  if (blocks.empty()) return "[\n  ]";
  std::string s = "[";
  for (std::size_t i = 0; i < blocks.size(); ++i) s += (i == 0 ? "\n    " : ",\n    ") + blocks[i];
  return s + "\n  ]";
}

// FNV-1a: the campaign's identity (what the runs depend on), so that a merge refuses shards of different campaigns.
std::string Digest(const CampaignSpec& spec) {
  std::ostringstream os;
  os << std::setprecision(17) << spec.name << '\n' << spec.kind << '\n' << spec.seed << '\n' << ScenarioToYaml(spec.base);
  if (spec.kind == "obstacles") {
    const ObstacleCampaign& c = spec.obstacles;
    os << c.runs;
    for (const Range& r : {c.count, c.radius_m, c.entry_time_s, c.speed_mps, c.stop_x_m, c.stop_offset_m,
                           c.start_distance_m})
      os << ' ' << r.lo << ' ' << r.hi;
    os << ' ' << c.goal_clearance_m;
    if (c.push_impulse_ns.hi > 0.0)  // campaigns without pushes keep their former identity
      os << " push " << c.push_impulse_ns.lo << ' ' << c.push_impulse_ns.hi << ' ' << c.push_time_s.lo << ' '
         << c.push_time_s.hi << ' ' << c.push_duration_s;
  } else {
    const PushCampaign& p = spec.push;
    os << p.phases << ' ' << p.directions << ' ' << p.duration_s << ' ' << p.impulse_ns.lo << ' ' << p.impulse_ns.hi
       << ' ' << p.tolerance_ns << ' ' << p.first_push_step << ' ' << p.settle_s << ' ' << p.max_cells;
  }
  os << '\n' << spec.config << '\n' << (spec.config.empty() ? std::string() : ReadFile(spec.config));
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : os.str()) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// ---- One run's outcome (failure taxonomy, campaign.hpp) -----------------------------------------------------------

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct RunOutcome {
  bool finished = false;  // summary.json exists
  bool fell = false;
  bool contact = false;
  bool goal = false;
  bool unreachable = false;
  bool fall_fault = false;
  bool any_fault = false;
  int collisions = 0;
  int exit_code = 0;
  long long side_switches = 0;  // summary planner.side_switches
  long long foot_overlap_ticks = 0;  // summary foot_overlap_ticks (the simulation does not collide the feet)
  std::string first_fault;  // "" = none
  double first_fault_s = kNaN, first_contact_s = kNaN, fall_s = kNaN;
  std::string summary = "null";  // raw JSON
  std::string outcome = "crashed";
};

/// Times from log.csv: the first row with a contact (running minimum clearance 0), the first with the base below
/// 0.5 m, and the time of each cycle in `cycles` (the first row at or after it; extrapolated past the end).
void ScanLog(const std::string& path, const std::vector<long long>& cycles, double* contact_s, double* low_s,
             std::vector<double>* cycle_s) {
  cycle_s->assign(cycles.size(), kNaN);
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return;
  int ct = -1, cc = -1, ccl = -1, cob = -1, cz = -1;
  {
    std::stringstream hs(line);
    std::string col;
    for (int k = 0; std::getline(hs, col, ','); ++k) {
      if (col == "t") ct = k;
      else if (col == "cycle") cc = k;
      else if (col == "clearance") ccl = k;
      else if (col == "obstacles") cob = k;
      else if (col == "true_z") cz = k;
    }
  }
  if (ct < 0 || cc < 0) return;
  const int last = std::max({ct, cc, ccl, cob, cz});
  std::vector<double> f(static_cast<std::size_t>(last + 1), kNaN);
  double t0 = kNaN, c0 = kNaN, t1 = kNaN, c1 = kNaN;
  while (std::getline(in, line)) {
    std::size_t b = 0;
    for (int k = 0; k <= last && b <= line.size(); ++k) {
      const std::size_t e = std::min(line.find(',', b), line.size());
      f[static_cast<std::size_t>(k)] = std::strtod(line.c_str() + b, nullptr);
      b = e + 1;
    }
    const double t = f[static_cast<std::size_t>(ct)], cyc = f[static_cast<std::size_t>(cc)];
    if (std::isnan(t0)) {
      t0 = t;
      c0 = cyc;
    }
    t1 = t;
    c1 = cyc;
    if (ccl >= 0 && cob >= 0 && std::isnan(*contact_s) && f[static_cast<std::size_t>(cob)] > 0 &&
        f[static_cast<std::size_t>(ccl)] <= 0.0)
      *contact_s = t;
    if (cz >= 0 && std::isnan(*low_s) && f[static_cast<std::size_t>(cz)] < 0.5) *low_s = t;
    for (std::size_t i = 0; i < cycles.size(); ++i)
      if (std::isnan((*cycle_s)[i]) && cyc >= static_cast<double>(cycles[i])) (*cycle_s)[i] = t;
  }
  if (c1 > c0)
    for (std::size_t i = 0; i < cycles.size(); ++i)
      if (std::isnan((*cycle_s)[i])) (*cycle_s)[i] = t1 + (static_cast<double>(cycles[i]) - c1) * (t1 - t0) / (c1 - c0);
}

std::string Classify(const RunOutcome& o, bool has_goal) {
  if (!o.finished || (o.exit_code != 0 && !o.any_fault)) return "crashed";
  if (o.contact && !(o.fell && !std::isnan(o.fall_s) && !std::isnan(o.first_contact_s) && o.fall_s < o.first_contact_s))
    return "contact";
  if (o.fell || o.fall_fault) return "fall";
  if (o.unreachable) return "unreachable";
  if (has_goal && !o.goal) return "short_of_goal";
  return "success";
}

RunOutcome ReadOutcome(const std::string& dir, int exit_code, bool has_goal) {
  RunOutcome o;
  o.exit_code = exit_code;
  std::string text = ReadFile(dir + "/summary.json");
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back())) != 0) text.pop_back();
  Members m;
  if (!text.empty()) {
    try {
      m = ObjectMembers(text, dir + "/summary.json");
      o.finished = true;
      o.summary = text;
    } catch (const core::ConfigError&) {  // a half-written summary: the run crashed
    }
  }
  if (!o.finished) {
    o.outcome = Classify(o, has_goal);
    return o;
  }
  const std::string* fell = Find(m, "fell");
  o.fell = fell == nullptr || *fell != "false";
  const std::string* col = Find(m, "collisions");
  o.collisions = col == nullptr ? 1 : std::atoi(col->c_str());
  o.contact = o.collisions > 0;
  if (const std::string* fo = Find(m, "foot_overlap_ticks")) o.foot_overlap_ticks = std::atoll(fo->c_str());
  const std::string* goal = Find(m, "goal_reached");
  o.goal = goal != nullptr && *goal == "true";
  const std::string* unreachable = Find(m, "goal_unreachable");  // goal-form walks (summary.json)
  o.unreachable = unreachable != nullptr && *unreachable == "true";
  if (const std::string* planner = Find(m, "planner")) {
    const Members pm = ObjectMembers(*planner, dir + "/summary.json planner");
    if (const std::string* sw = Find(pm, "side_switches")) o.side_switches = std::atoll(sw->c_str());
  }
  std::vector<std::string> ids;
  std::vector<long long> cycles;
  if (const std::string* faults = Find(m, "faults")) {
    for (const std::string& f : ArrayElements(*faults, dir + "/summary.json faults")) {
      const Members fm = ObjectMembers(f, dir + "/summary.json faults");
      ids.push_back(Unquote(Need(fm, "id", dir + "/summary.json faults")));
      cycles.push_back(std::atoll(Need(fm, "cycle", dir + "/summary.json faults").c_str()));
    }
  }
  o.any_fault = !ids.empty();
  double low_s = kNaN;
  std::vector<double> cycle_s;
  ScanLog(dir + "/log.csv", cycles, &o.first_contact_s, &low_s, &cycle_s);
  if (!o.contact) o.first_contact_s = kNaN;
  std::size_t first = ids.size();
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (first == ids.size() || cycles[i] < cycles[first]) first = i;
    if (ids[i] == "fall") {
      o.fall_fault = true;
      o.fall_s = cycle_s[i];
    }
    if (ids[i] == "goal_unreachable") o.unreachable = true;
  }
  if (first < ids.size()) {
    o.first_fault = ids[first];
    o.first_fault_s = cycle_s[first];
  }
  if (std::isnan(o.fall_s) && o.fell) o.fall_s = low_s;
  o.outcome = Classify(o, has_goal);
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
    exit_code_[tag] = WIFEXITED(status) ? WEXITSTATUS(status) : (WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 255);
    done_.push_back(tag);
    return tag;
  }
  bool busy() const { return !running_.empty(); }
  std::deque<int>& done() { return done_; }
  /// Exit code of a finished child (128 + signal when killed).
  int exit_code(int tag) const {
    const auto it = exit_code_.find(tag);
    return it == exit_code_.end() ? 255 : it->second;
  }

 private:
  int jobs_;
  std::map<pid_t, int> running_;
  std::map<int, int> exit_code_;
  std::deque<int> done_;
};

class Progress {
 public:
  Progress(int total, bool quiet, const char* prefix = "campaign")
      : total_(total), quiet_(quiet), prefix_(prefix), t0_(std::chrono::steady_clock::now()) {}
  void Update(int done, int ok, const char* what) {
    if (quiet_) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double eta = done > 0 ? el / done * (total_ - done) : 0.0;
    char rate[64] = "";
    if (ok >= 0) std::snprintf(rate, sizeof rate, ", %d succeeded (%.1f %%)", ok, done > 0 ? 100.0 * ok / done : 0.0);
    std::printf("%s: %d/%d %s done%s, elapsed %dm%02ds, ETA %dm%02ds\n", prefix_, done, total_, what, rate,
                static_cast<int>(el) / 60, static_cast<int>(el) % 60, static_cast<int>(eta) / 60,
                static_cast<int>(eta) % 60);
    std::fflush(stdout);
  }

 private:
  int total_;
  bool quiet_;
  const char* prefix_;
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
  std::error_code ec;
  if (fs::exists(run_dir + "/scenario.yaml", ec))
    fs::copy_file(run_dir + "/scenario.yaml", out + "/failures/" + std::to_string(index) + ".yaml",
                  fs::copy_options::overwrite_existing);
  std::ofstream(out + "/failures/" + std::to_string(index) + ".cmd")
      << "strider-sim --scenario failures/" << index << ".yaml --seed " << seed
      << (spec.config.empty() ? "" : " --config '" + spec.config + "'") << " --out rerun_" << index << "\n";
}

Members Header(const CampaignSpec& spec) {
  Members h = {{"name", JStr(spec.name)}, {"kind", JStr(spec.kind)}, {"seed", JInt(static_cast<long long>(spec.seed))},
               {"config", JStr(spec.config)}, {"campaign_digest", JStr(Digest(spec))}};
  if (spec.kind == "obstacles") {
    h.emplace_back("campaign_runs", JInt(spec.obstacles.runs));
  } else {
    const PushCampaign& p = spec.push;
    const int cells = p.max_cells > 0 ? std::min(p.max_cells, p.phases * p.directions) : p.phases * p.directions;
    h.emplace_back("campaign_cells", JInt(cells));
    h.emplace_back("push_duration_s", JNum(p.duration_s));
    h.emplace_back("tolerance_ns", JNum(p.tolerance_ns));
    JsonWriter r;
    r.Numbers(nullptr, {p.impulse_ns.lo, p.impulse_ns.hi});
    h.emplace_back("impulse_range_ns", Indent(r.str(), 2));
  }
  return h;
}

void AddShard(Members* doc, const Shard& shard) {
  if (shard.given) doc->emplace_back("shard", "{\"k\": " + JInt(shard.k) + ", \"n\": " + JInt(shard.n) + "}");
}

/// A per-run count of the run blocks (a member such as side_switches): its sum, its largest value, the runs with any.
struct RunCount {
  long long total = 0, max = 0;
  int runs_with_any = 0;
  void Add(const Members& run, const char* key) {
    const std::string* v = Find(run, key);
    if (v == nullptr) return;
    const long long k = std::atoll(v->c_str());
    total += k;
    max = std::max(max, k);
    runs_with_any += k > 0 ? 1 : 0;
  }
};

/// campaign.json of an obstacle campaign (or shard) from its header and the run blocks (by index).
std::string ObstacleDoc(Members doc, const std::vector<std::string>& runs, const Shard& shard,
                        std::map<std::string, int>* counts_out = nullptr) {
  AddShard(&doc, shard);
  doc.emplace_back("runs", ArrayOf(runs));
  std::map<std::string, int> counts;
  for (const char* k : kOutcomes) counts[k] = 0;
  std::vector<int> failed;
  RunCount switches, overlap;
  for (const std::string& r : runs) {
    const Members m = ObjectMembers(r, "campaign.json run");
    const std::string outcome = Unquote(Need(m, "outcome", "campaign.json run"));
    ++counts[outcome];
    switches.Add(m, "side_switches");
    overlap.Add(m, "foot_overlap_ticks");
    if (outcome != "success") failed.push_back(std::atoi(Need(m, "index", "campaign.json run").c_str()));
  }
  const int n = static_cast<int>(runs.size()), ok = counts["success"];
  JsonWriter t;
  t.BeginObject().Integer("runs", n).Integer("successes", ok).Number("success_rate", n > 0 ? 1.0 * ok / n : 0.0);
  t.BeginObject("outcomes");
  for (const char* k : kOutcomes) t.Integer(k, counts[k]);
  t.EndObject().BeginArray("failed_runs");
  for (const int i : failed) t.Integer(nullptr, i);
  t.EndArray();
  t.BeginObject("side_switches").Integer("total", switches.total).Integer("runs_with_any", switches.runs_with_any)
      .Integer("max_per_run", switches.max).EndObject();
  t.BeginObject("foot_overlap").Integer("runs_with_any", overlap.runs_with_any)
      .Integer("max_ticks_per_run", overlap.max).EndObject();
  t.EndObject();
  doc.emplace_back("totals", Indent(t.str(), 2));
  if (counts_out != nullptr) *counts_out = counts;
  return WriteDoc(doc);
}

std::string CountsText(const std::map<std::string, int>& counts) {
  std::string s;
  for (const char* k : kOutcomes) {
    const auto it = counts.find(k);
    if (it == counts.end() || it->second == 0) continue;
    s += (s.empty() ? "" : ", ") + std::to_string(it->second) + " " + k;
  }
  return s;
}

// ---- Obstacle campaign -----------------------------------------------------------------------------------------

std::string ObstacleRunBlock(int i, std::uint64_t seed, const Scenario& s, const RunOutcome& o) {
  JsonWriter j;
  j.BeginObject().Integer("index", i).Integer("seed", static_cast<long long>(seed));
  j.Integer("obstacle_count", static_cast<long long>(s.obstacles.size()));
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
  if (s.walk.goal) j.Numbers("goal", {s.walk.goal->x(), s.walk.goal->y(), s.walk.goal->z()});
  if (!s.pushes.empty()) {  // a campaign run has at most one (GenerateObstacleRun)
    const PushSpec& p = s.pushes.front();
    const double heading = std::atan2(p.force_n.y(), p.force_n.x()) - s.walk.heading_rad;
    j.BeginObject("push")
        .Number("at_s", p.at_s)
        .Number("impulse_ns", p.force_n.norm() * p.duration_s)
        .Number("direction_deg", std::remainder(heading, 2.0 * M_PI) * 180.0 / M_PI)
        .EndObject();
  }
  j.Number("duration_s", s.duration_s);
  j.String("outcome", o.outcome).Bool("success", o.outcome == "success").Bool("fell", o.fell).Bool("contact", o.contact);
  if (o.first_fault.empty()) j.Raw("first_fault", "null");
  else j.String("first_fault", o.first_fault);
  j.Number("first_fault_s", o.first_fault_s).Number("first_contact_s", o.first_contact_s).Number("fall_s", o.fall_s);
  j.Integer("side_switches", o.side_switches);
  j.Integer("foot_overlap_ticks", o.foot_overlap_ticks);
  j.Integer("exit_code", o.exit_code).Raw("summary", o.summary).EndObject();
  return Indent(j.str(), 4);
}

int RunObstacles(const CampaignSpec& spec, const std::string& exe, const std::string& out, bool quiet,
                 const Shard& shard) {
  const int n = spec.obstacles.runs;
  const bool has_goal = spec.base.goal_x_m.has_value() || spec.base.walk.goal.has_value();
  std::vector<int> mine;
  for (int i = 0; i < n; ++i)
    if (shard.Has(i)) mine.push_back(i);
  std::vector<Scenario> scenarios(static_cast<std::size_t>(n));
  std::vector<std::uint64_t> seeds(static_cast<std::size_t>(n));
  ProcessPool pool(Jobs(spec));
  Progress progress(static_cast<int>(mine.size()), quiet);
  std::vector<RunOutcome> outcome(static_cast<std::size_t>(n));
  int done = 0, ok = 0;
  auto collect = [&](int tag) {
    const std::string dir = out + "/runs/" + std::to_string(tag);
    RunOutcome o = ReadOutcome(dir, pool.exit_code(tag), has_goal);
    if (o.outcome == "success") ++ok;
    else WriteFailure(spec, out, tag, dir, seeds[static_cast<std::size_t>(tag)]);
    outcome[static_cast<std::size_t>(tag)] = std::move(o);
    progress.Update(++done, ok, "runs");
  };
  auto drain = [&] {
    while (!pool.done().empty()) {
      collect(pool.done().front());
      pool.done().pop_front();
    }
  };
  for (const int i : mine) {
    const auto k = static_cast<std::size_t>(i);
    scenarios[k] = GenerateObstacleRun(spec, i);
    seeds[k] = RunSeed(spec.seed, i);  // per run index: the result does not depend on the shard that ran it
    const std::string dir = out + "/runs/" + std::to_string(i);
    fs::create_directories(dir);
    std::ofstream(dir + "/scenario.yaml") << ScenarioToYaml(scenarios[k]);
    if (!pool.Start(SimArgs(spec, exe, dir, seeds[k]), i)) {
      std::fprintf(stderr, "campaign: cannot start %s; stopped (the finished runs are in %s/runs)\n", exe.c_str(),
                   out.c_str());
      while (pool.busy()) pool.WaitOne();
      return 1;
    }
    drain();
  }
  while (pool.busy()) pool.WaitOne();
  drain();

  std::vector<std::string> blocks;
  for (const int i : mine) {
    const auto k = static_cast<std::size_t>(i);
    blocks.push_back(ObstacleRunBlock(i, seeds[k], scenarios[k], outcome[k]));
  }
  std::map<std::string, int> counts;
  std::ofstream(out + "/campaign.json") << ObstacleDoc(Header(spec), blocks, shard, &counts);
  const int m = static_cast<int>(mine.size());
  if (!quiet)
    std::printf("campaign: %s%s: %d/%d runs succeeded (%.1f %%; %s); %s/campaign.json\n", spec.name.c_str(),
                shard.given ? (" shard " + std::to_string(shard.k) + "/" + std::to_string(shard.n)).c_str() : "", ok,
                m, m > 0 ? 100.0 * ok / m : 0.0, CountsText(counts).c_str(), out.c_str());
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

// Run directory of a cell's probe: runs/<cell * 100 + probe> (a bisection takes at most 18 probes), the same
// whichever shard runs the cell.
constexpr int kProbesPerCell = 100;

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

std::string CellBlock(const CampaignSpec& spec, int k, const Cell& c) {
  const PushCampaign& p = spec.push;
  double t = 0.0;
  (void)PushRun(spec, c, 0.0, &t);
  JsonWriter j;
  j.BeginObject()
      .Integer("cell", k)
      .Integer("phase", c.phase)
      .Number("phase_fraction", static_cast<double>(c.phase) / p.phases)
      .Integer("direction", c.direction)
      .Number("direction_deg", 360.0 * c.direction / p.directions)
      .Number("push_time_s", t)
      .Number("max_survived_impulse_ns", c.lo)
      .Bool("survived_whole_range", c.lo >= p.impulse_ns.hi)
      .Integer("probes", c.probes)
      .EndObject();
  return Indent(j.str(), 4);
}

/// campaign.json of a push map (or shard) from its header and the cell blocks (by cell index).
std::string PushDoc(Members doc, const std::vector<std::string>& cells, const Shard& shard, double* forward_min_out,
                    int* probes_out) {
  AddShard(&doc, shard);
  doc.emplace_back("cells", ArrayOf(cells));
  double forward_min = std::numeric_limits<double>::infinity();
  long long probes = 0;
  for (const std::string& c : cells) {
    const Members m = ObjectMembers(c, "campaign.json cell");
    if (Need(m, "direction", "campaign.json cell") == "0")
      forward_min = std::min(forward_min, std::strtod(Need(m, "max_survived_impulse_ns", "campaign.json cell").c_str(), nullptr));
    probes += std::atoll(Need(m, "probes", "campaign.json cell").c_str());
  }
  // The paper's pushes: 2.5 m_r = 97.5 N for 0.1 s = 9.75 N s, forward.
  JsonWriter pp;
  pp.BeginObject()
      .Number("impulse_ns", 9.75)
      .Number("min_forward_survived_ns", forward_min)
      .Bool("inside_survived_region", forward_min >= 9.75)
      .EndObject();
  doc.emplace_back("paper_push", Indent(pp.str(), 2));
  doc.emplace_back("probes", JInt(probes));
  if (forward_min_out != nullptr) *forward_min_out = forward_min;
  if (probes_out != nullptr) *probes_out = static_cast<int>(probes);
  return WriteDoc(doc);
}

std::vector<Cell> Cells(const CampaignSpec& spec) {
  const PushCampaign& p = spec.push;
  std::vector<Cell> cells;
  for (int ph = 0; ph < p.phases; ++ph)
    for (int d = 0; d < p.directions; ++d) cells.push_back(Cell{ph, d, p.impulse_ns.lo, p.impulse_ns.hi});
  if (p.max_cells > 0 && static_cast<int>(cells.size()) > p.max_cells) cells.resize(static_cast<std::size_t>(p.max_cells));
  return cells;
}

int RunPushMap(const CampaignSpec& spec, const std::string& exe, const std::string& out, bool quiet,
               const Shard& shard) {
  const PushCampaign& p = spec.push;
  std::vector<Cell> cells = Cells(spec);
  const int total = static_cast<int>(cells.size());
  std::vector<int> mine;
  for (int k = 0; k < total; ++k)
    if (shard.Has(k)) mine.push_back(k);
  const int n = static_cast<int>(mine.size());
  ProcessPool pool(Jobs(spec));
  Progress progress(n, quiet);
  std::vector<bool> busy(cells.size(), false);
  int cells_done = 0;
  std::map<int, std::string> probe_dir;
  const std::uint64_t seed = RunSeed(spec.seed, 0);
  auto next_probe = [&](Cell& c) { c.probe = !c.hi_tested ? c.hi : 0.5 * (c.lo + c.hi); };
  for (auto& c : cells) next_probe(c);
  auto finish_probe = [&](int tag) {
    const int k = tag / kProbesPerCell;
    Cell& c = cells[static_cast<std::size_t>(k)];
    busy[static_cast<std::size_t>(k)] = false;
    const RunOutcome o = ReadOutcome(probe_dir[tag], pool.exit_code(tag), false);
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
    if (!c.done && (c.hi - c.lo <= p.tolerance_ns || c.probes + 1 >= kProbesPerCell)) c.done = true;
    if (c.done) {
      ++cells_done;
      progress.Update(cells_done, cells_done, "cells");
    } else {
      next_probe(c);
    }
  };
  auto drain = [&] {
    while (!pool.done().empty()) {
      finish_probe(pool.done().front());
      pool.done().pop_front();
    }
  };
  while (cells_done < n) {
    bool started = false;
    for (const int k : mine) {
      Cell& c = cells[static_cast<std::size_t>(k)];
      if (c.done || busy[static_cast<std::size_t>(k)]) continue;
      double t = 0.0;
      const Scenario s = PushRun(spec, c, c.probe, &t);
      const int tag = k * kProbesPerCell + c.probes;
      const std::string dir = out + "/runs/" + std::to_string(tag);
      fs::create_directories(dir);
      std::ofstream(dir + "/scenario.yaml") << ScenarioToYaml(s);
      probe_dir[tag] = dir;
      busy[static_cast<std::size_t>(k)] = true;
      if (!pool.Start(SimArgs(spec, exe, dir, seed), tag)) {
        std::fprintf(stderr, "campaign: cannot start %s; stopped (the finished runs are in %s/runs)\n", exe.c_str(),
                     out.c_str());
        while (pool.busy()) pool.WaitOne();
        return 1;
      }
      started = true;
      drain();
    }
    if (!started) pool.WaitOne();
    drain();
  }

  std::vector<std::string> blocks;
  for (const int k : mine) blocks.push_back(CellBlock(spec, k, cells[static_cast<std::size_t>(k)]));
  double forward_min = 0.0;
  int probes = 0;
  std::ofstream(out + "/campaign.json") << PushDoc(Header(spec), blocks, shard, &forward_min, &probes);
  if (!quiet)
    std::printf("campaign: %s: %d cells, %d runs; forward push survived up to %.2f N s in every phase tested "
                "(paper: 9.75 N s); %s/campaign.json\n",
                spec.name.c_str(), n, probes, forward_min, out.c_str());
  return 0;
}

// ---- Merging shard outputs ---------------------------------------------------------------------------------------

/// Hard-links (else copies) every file under src into dst, replacing what is there.
void LinkTree(const fs::path& src, const fs::path& dst) {
  std::error_code ec;
  if (!fs::is_directory(src, ec)) return;
  fs::create_directories(dst);
  for (const auto& e : fs::recursive_directory_iterator(src)) {
    const fs::path to = dst / fs::relative(e.path(), src);
    if (e.is_directory()) {
      fs::create_directories(to);
      continue;
    }
    fs::remove(to, ec);
    fs::create_hard_link(e.path(), to, ec);
    if (ec) fs::copy_file(e.path(), to, fs::copy_options::overwrite_existing);
  }
}

/// The run block with its summary's log.dir pointing into the merged directory (as the unsharded run writes it).
std::string Relocate(const std::string& block, const std::string& out, int index) {
  const std::string key = "\"dir\": \"";
  const auto p = block.find(key);
  if (p == std::string::npos) return block;
  const auto b = p + key.size();
  const auto e = ValueEnd(block, b - 1, "campaign.json run") - 1;  // closing quote
  const std::string suffix = "/runs/" + std::to_string(index);
  const std::string old = block.substr(b, e - b);
  if (old.size() < suffix.size() || old.compare(old.size() - suffix.size(), suffix.size(), suffix) != 0) return block;
  const std::string q = JStr(out + suffix);
  return block.substr(0, b - 1) + q + block.substr(e + 1);
}

std::string IndexList(const std::vector<int>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size() && i < 40; ++i) s += (i == 0 ? "" : ", ") + std::to_string(v[i]);
  if (v.size() > 40) s += ", ... (" + std::to_string(v.size()) + " in all)";
  return s;
}

std::string AbsoluteDir(const std::string& d) {
  std::string s = fs::absolute(d).lexically_normal().string();
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}

}  // namespace

Shard ParseShard(const std::string& text) {
  const std::string err = "--shard: expected K/N with 1 <= K <= N <= 1000, got '" + text + "'";
  const auto slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 >= text.size()) throw core::ConfigError(err);
  auto number = [&](const std::string& s) {
    if (s.empty() || s.size() > 4) throw core::ConfigError(err);
    for (const char c : s)
      if (c < '0' || c > '9') throw core::ConfigError(err);
    return std::atoi(s.c_str());
  };
  Shard sh;
  sh.k = number(text.substr(0, slash));
  sh.n = number(text.substr(slash + 1));
  sh.given = true;
  if (sh.k < 1 || sh.k > sh.n || sh.n > 1000) throw core::ConfigError(err);
  return sh;
}

int MergeCampaign(const std::vector<std::string>& shard_dirs, const std::string& out_dir, bool quiet) {
  const std::string where = "--campaign-merge";
  if (shard_dirs.empty()) throw core::ConfigError(where + ": needs one or more shard directories (DIR...)");
  const std::string out = AbsoluteDir(out_dir);
  std::error_code ec;
  struct Input {
    std::string dir;
    Members doc;
  };
  std::vector<Input> in;
  for (const std::string& d : shard_dirs) {
    if (AbsoluteDir(d) == out) throw core::ConfigError(where + ": --out " + out_dir + " is one of the shard directories");
    const std::string path = d + "/campaign.json";
    const std::string text = ReadFile(path);
    if (text.empty())
      throw core::ConfigError(where + ": " + path + ": missing or empty (not a campaign output directory)");
    in.push_back({d, ObjectMembers(text, where + ": " + path)});
  }
  // Shards of one campaign: the same header (name, kind, seed, config, campaign_digest and the kind's parameters).
  const std::set<std::string> body = {"shard", "runs", "cells", "totals", "paper_push", "probes"};
  Members header;
  for (const auto& kv : in[0].doc)
    if (body.count(kv.first) == 0) header.push_back(kv);
  if (Find(header, "campaign_digest") == nullptr)
    throw core::ConfigError(where + ": " + in[0].dir + "/campaign.json has no campaign_digest (written before "
                            "sharding existed); rerun it");
  for (const Input& s : in) {
    for (const auto& kv : header) {
      const std::string* v = Find(s.doc, kv.first);
      if (v == nullptr || *v != kv.second)
        throw core::ConfigError(where + ": " + s.dir + "/campaign.json has " + kv.first + " " +
                                (v == nullptr ? "missing" : *v) + " but " + in[0].dir + " has " + kv.second +
                                ": the shards come from different campaigns (campaign file, seed or config)");
    }
    for (const auto& kv : s.doc)
      if (body.count(kv.first) == 0 && Find(header, kv.first) == nullptr)
        throw core::ConfigError(where + ": " + s.dir + "/campaign.json has " + kv.first + " but " + in[0].dir +
                                " has not: the shards come from different campaigns");
  }
  const std::string kind = Unquote(Need(header, "kind", where));
  const bool push = kind == "push_map";
  const char* list_key = push ? "cells" : "runs";
  const char* index_key = push ? "cell" : "index";
  const char* what = push ? "cell" : "run";
  const int total = std::atoi(
      Need(header, push ? "campaign_cells" : "campaign_runs", where + ": " + in[0].dir + "/campaign.json").c_str());
  std::map<int, std::pair<std::string, std::size_t>> items;  // index -> block, input
  int cell_count = 0;
  Progress progress(static_cast<int>(in.size()), quiet, "campaign-merge");
  for (std::size_t si = 0; si < in.size(); ++si) {
    const Input& s = in[si];
    const std::string ctx = where + ": " + s.dir + "/campaign.json";
    for (const std::string& b : ArrayElements(Need(s.doc, list_key, ctx), ctx)) {
      const Members m = ObjectMembers(b, ctx);
      const std::string* idx = Find(m, index_key);
      if (idx == nullptr) throw core::ConfigError(ctx + ": a " + std::string(what) + " without \"" + index_key + "\"");
      const int i = std::atoi(idx->c_str());
      if (i < 0 || i >= total)
        throw core::ConfigError(ctx + ": " + what + " " + std::to_string(i) + " outside 0.." + std::to_string(total - 1));
      const auto it = items.find(i);
      if (it != items.end())
        throw core::ConfigError(where + ": " + what + " " + std::to_string(i) + " is in both " + in[it->second.second].dir +
                                " and " + s.dir + " (overlapping shards)");
      items[i] = {b, si};
      cell_count = std::max(cell_count, i + 1);
    }
    progress.Update(static_cast<int>(si + 1), -1, "shards");
  }
  if (cell_count > total)
    throw core::ConfigError(where + ": " + what + " " + std::to_string(cell_count - 1) + " outside 0.." +
                            std::to_string(total - 1));
  std::vector<int> missing;
  for (int i = 0; i < total; ++i)
    if (items.count(i) == 0) missing.push_back(i);
  if (!missing.empty())
    throw core::ConfigError(where + ": missing " + what + "s " + IndexList(missing) + " of 0.." +
                            std::to_string(total - 1) + ": merge the output of every shard K/N (K = 1..N)");
  std::vector<std::string> blocks;
  for (const auto& kv : items) blocks.push_back(push ? kv.second.first : Relocate(kv.second.first, out, kv.first));
  fs::create_directories(out);
  for (const Input& s : in) {
    LinkTree(fs::path(s.dir) / "runs", fs::path(out) / "runs");
    LinkTree(fs::path(s.dir) / "failures", fs::path(out) / "failures");
  }
  const std::string name = Unquote(Need(header, "name", where));
  if (push) {
    double forward_min = 0.0;
    int probes = 0;
    std::ofstream(out + "/campaign.json") << PushDoc(header, blocks, Shard{}, &forward_min, &probes);
    if (!quiet)
      std::printf("campaign-merge: %s: %d shards, %d cells, %d runs; forward push survived up to %.2f N s; "
                  "%s/campaign.json\n",
                  name.c_str(), static_cast<int>(in.size()), total, probes, forward_min, out.c_str());
  } else {
    std::map<std::string, int> counts;
    std::ofstream(out + "/campaign.json") << ObstacleDoc(header, blocks, Shard{}, &counts);
    if (!quiet)
      std::printf("campaign-merge: %s: %d shards, %d/%d runs succeeded (%.1f %%; %s); %s/campaign.json\n",
                  name.c_str(), static_cast<int>(in.size()), counts["success"], total,
                  total > 0 ? 100.0 * counts["success"] / total : 0.0, CountsText(counts).c_str(), out.c_str());
  }
  (void)ec;
  return 0;
}

int CampaignMergeMain(int argc, char** argv) {
  std::vector<std::string> dirs;
  std::string out;
  bool quiet = false, in_list = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--campaign-merge") {
      in_list = true;
    } else if (a == "--out" || a.rfind("--out=", 0) == 0) {
      if (a == "--out" && i + 1 >= argc) throw UsageError{"strider-sim: --out needs a value (DIR)"};
      out = a == "--out" ? argv[++i] : a.substr(6);
      in_list = false;
    } else if (a == "--quiet") {
      quiet = true;
      in_list = false;
    } else if (a.rfind("--", 0) == 0) {
      throw UsageError{"strider-sim: --campaign-merge takes only shard directories, --out DIR and --quiet (got '" + a +
                       "')"};
    } else if (in_list) {
      dirs.push_back(a);
    } else {
      throw UsageError{"strider-sim: unexpected argument '" + a + "' (shard directories follow --campaign-merge)"};
    }
  }
  if (dirs.empty()) throw UsageError{"strider-sim: --campaign-merge: needs one or more shard directories (DIR...)"};
  if (out.empty()) throw UsageError{"strider-sim: --campaign-merge: needs --out DIR (the merged campaign directory)"};
  const int rc = MergeCampaign(dirs, out, quiet);
  if (rc == 0) RunCampaignPlots(out, quiet);
  return rc;
}

void RunCampaignPlots(const std::string& out, bool quiet) {
  std::error_code ec;
  const std::string plot = config::DataDir() + "/../tools/plot_campaign.py";
  if (!fs::exists(plot, ec) || !fs::exists("/usr/bin/python3", ec)) return;
  const std::string cmd = "/usr/bin/python3 '" + plot + "' '" + out + "'" + (quiet ? " >/dev/null" : "");
  if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "strider-sim: campaign plots failed (%s)\n", cmd.c_str());
}


namespace {

constexpr int kMaxExtendsDepth = 4;

CampaignSpec LoadCampaignFile(const std::string& path, int depth) {
  auto top = YamlMap::LoadFile(path);
  CampaignSpec s;
  // `extends: other.yaml` (next to this file): that campaign's parameters, with this file's keys on top (another
  // seed or run count without repeating the parameter block). The base and the kind are the extended file's.
  const bool extends = top.Has("extends");
  if (extends) {
    if (depth >= kMaxExtendsDepth)
      top.Fail("extends", "nests more than " + std::to_string(kMaxExtendsDepth) + " campaign files (a cycle?)");
    const std::string parent = top.String("extends");
    s = LoadCampaignFile((fs::path(path).parent_path() / parent).string(), depth + 1);
    if (top.Has("base")) top.Fail("base", "is not allowed with extends (the base is the extended campaign's)");
    if (top.Has("kind") && top.Choice("kind", {"obstacles", "push_map"}) != s.kind)
      top.Fail("kind", "must be the extended campaign's (" + s.kind + ")");
  }
  s.name = top.String("name");
  if (!extends) s.kind = top.Choice("kind", {"obstacles", "push_map"});
  // Defaults: the extended campaign's, else CampaignSpec's (seed 1, jobs 0).
  s.seed = static_cast<std::uint64_t>(top.Int("seed", 0, 2147483647, static_cast<int>(s.seed)));
  s.jobs = top.Int("jobs", 0, 256, s.jobs);
  if (!extends) {
    const std::string base = top.String("base");
    s.base = LoadScenario(base.find('/') == std::string::npos && base.find(".yaml") == std::string::npos
                              ? base
                              : (fs::path(path).parent_path() / base).string());
    if (!s.base.walk.enabled) throw core::ConfigError(top.Where("base") + ": the base scenario must walk");
  }
  s.base.duration_s = top.Double("duration_s", 1.0, 600.0, "s", s.base.duration_s);
  s.base.pushes.clear();
  s.base.obstacles.clear();
  if (s.kind == "obstacles") {
    std::optional<YamlMap> om = extends ? top.OptionalMap("obstacles") : std::optional<YamlMap>(top.Map("obstacles"));
    if (om) {
      YamlMap& o = *om;
      auto& c = s.obstacles;
      c.runs = o.Int("runs", 1, 100000, extends ? std::optional<int>(c.runs) : std::nullopt);
      c.count = ReadRange(o, "count", 1, core::kMaxObstacles, "", c.count);
      c.radius_m = ReadRange(o, "radius_m", 0.05, 1.0, "m", c.radius_m);
      c.entry_time_s = ReadRange(o, "entry_time_s", 0.0, 600.0, "s", c.entry_time_s);
      c.speed_mps = ReadRange(o, "speed_mps", 0.01, 5.0, "m/s", c.speed_mps);
      c.stop_x_m = ReadRange(o, "stop_x_m", -100.0, 100.0, "m", c.stop_x_m);
      c.stop_offset_m = ReadRange(o, "stop_offset_m", -2.0, 2.0, "m", c.stop_offset_m);
      c.start_distance_m = ReadRange(o, "start_distance_m", 0.5, 20.0, "m", c.start_distance_m);
      c.goal_clearance_m = o.Double("goal_clearance_m", 0.0, 5.0, "m", c.goal_clearance_m);
      c.push_impulse_ns = ReadRange(o, "push_impulse_ns", 0.0, 200.0, "N s", c.push_impulse_ns);
      c.push_time_s = ReadRange(o, "push_time_s", 0.0, 600.0, "s", c.push_time_s);
      c.push_duration_s = o.Double("push_duration_s", 0.01, 2.0, "s", c.push_duration_s);
      o.Finish();
    }
    const ObstacleCampaign& c = s.obstacles;
    if (c.push_impulse_ns.hi > 0.0 && c.push_time_s.hi + c.push_duration_s >= s.base.duration_s)
      throw core::ConfigError(top.Where("obstacles") + ".push_time_s = [" + JNum(c.push_time_s.lo) + ", " +
                              JNum(c.push_time_s.hi) + "] s: a push must end before the run's " +
                              JNum(s.base.duration_s) + " s");
    top.OptionalMap("push");
  } else {
    std::optional<YamlMap> pm = extends ? top.OptionalMap("push") : std::optional<YamlMap>(top.Map("push"));
    auto& c = s.push;
    if (pm) {
      YamlMap& p = *pm;
      c.phases = p.Int("phases", 1, 64, c.phases);
      c.directions = p.Int("directions", 1, 64, c.directions);
      c.duration_s = p.Double("duration_s", 0.01, 2.0, "s", c.duration_s);
      c.impulse_ns = ReadRange(p, "impulse_ns", 0.0, 500.0, "N s", c.impulse_ns);
      c.tolerance_ns = p.Double("tolerance_ns", 0.01, 100.0, "N s", c.tolerance_ns);
      c.first_push_step = p.Int("first_push_step", 1, 100, c.first_push_step);
      c.settle_s = p.Double("settle_s", 0.5, 60.0, "s", c.settle_s);
      c.max_cells = p.Int("max_cells", 0, 4096, c.max_cells);
      p.Finish();
    }
    top.OptionalMap("obstacles");
    if (c.first_push_step + 2 > s.base.walk.steps)
      throw core::ConfigError(top.Where("push") + ".first_push_step must leave at least two steps of the base walk");
  }
  top.Finish();
  return s;
}

}  // namespace

CampaignSpec LoadCampaign(const std::string& path) { return LoadCampaignFile(path, 0); }

namespace {

// Moves the goal of `s` forward along `fwd` until it is `clearance` from every obstacle's surface at rest; the
// duration grows by the steps of the added distance (max_step_length_m each).
void ClearGoal(double clearance, const core::Vec3& fwd, Scenario* s) {
  core::Vec3& goal = *s->walk.goal;
  double moved = 0.0;
  for (std::size_t pass = 0; pass <= s->obstacles.size(); ++pass) {
    bool clear = true;
    for (const ObstacleSpec& ob : s->obstacles) {
      const double need = ob.size.x() + clearance;
      const Eigen::Vector2d d(goal.x() - ob.stop_xyz.x(), goal.y() - ob.stop_xyz.y());
      if (d.norm() >= need) continue;
      // The larger root of |d + t fwd| = need: the first clear point ahead.
      const double along = d.x() * fwd.x() + d.y() * fwd.y();
      const double t = -along + std::sqrt(std::max(0.0, along * along - (d.squaredNorm() - need * need)));
      goal.x() += t * fwd.x();
      goal.y() += t * fwd.y();
      moved += t;
      clear = false;
    }
    if (clear) break;
  }
  if (moved > 0.0)
    s->duration_s += std::ceil(moved / s->walk.max_step_length_m) * s->walk.step_time_s;
}

}  // namespace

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
  if (s.walk.goal && c.goal_clearance_m > 0.0) ClearGoal(c.goal_clearance_m, fwd, &s);
  if (c.push_impulse_ns.hi > 0.0) {
    const double impulse = rng.Uniform(c.push_impulse_ns);
    const double at = rng.Uniform(c.push_time_s);
    const double a = h + rng.Uniform(Range{-M_PI, M_PI});  // relative to the walking direction
    const double f = impulse / c.push_duration_s;
    s.pushes = {PushSpec{at, core::Vec3(f * std::cos(a), f * std::sin(a), 0.0), c.push_duration_s}};
  }
  return s;
}

int RunCampaign(const CampaignSpec& spec, const std::string& sim_exe, const std::string& out_dir, bool quiet,
                const Shard& shard) {
  fs::create_directories(out_dir);
  // Children write into absolute run directories (summary.json log.dir), so that a merge can relocate them.
  const std::string out = AbsoluteDir(out_dir);
  if (!quiet)
    std::printf("campaign: %s (%s)%s, %d parallel runs, output in %s\n", spec.name.c_str(), spec.kind.c_str(),
                shard.given ? (", shard " + std::to_string(shard.k) + "/" + std::to_string(shard.n)).c_str() : "",
                Jobs(spec), out_dir.c_str());
  return spec.kind == "obstacles" ? RunObstacles(spec, sim_exe, out, quiet, shard)
                                  : RunPushMap(spec, sim_exe, out, quiet, shard);
}

}  // namespace strider::firmware
