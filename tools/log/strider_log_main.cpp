// SPDX-License-Identifier: MIT
// strider-log: the flight log's command-line reader.
//   strider-log info   PATH                       what a log holds: header, files, streams, damage, events
//   strider-log csv    PATH [--stream VIEW] [--from S] [--to S] [-o FILE]
//                      VIEW: log (default: the columns of the old log.csv), timing (timing.csv), or a stream
//   strider-log cut    PATH --from S --to S -o FILE.sfl   the records of [S, S] in one new log file
//   strider-log events PATH                       mode changes, faults, log degradation, operator commands
//   strider-log runs   ROOT                       the run directories under a log root, newest last
// PATH: a run directory, a log root (its latest run) or one .sfl file.
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "firmware/loaders/flight_log.hpp"

namespace {

namespace flog = strider::firmware::flog;
namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: strider-log info   PATH\n"
    "       strider-log csv    PATH [--stream log|timing|STREAM] [--from S] [--to S] [-o FILE]\n"
    "       strider-log cut    PATH --from S --to S -o FILE.sfl\n"
    "       strider-log events PATH\n"
    "       strider-log runs   ROOT\n"
    "PATH: a run directory, a log root (its latest run) or one .sfl file.\n";

int Usage(const char* why) {
  if (why != nullptr) std::fprintf(stderr, "strider-log: %s\n", why);
  std::fputs(kUsage, stderr);
  return 2;
}

bool Number(const char* s, double* v) {
  char* end = nullptr;
  *v = std::strtod(s, &end);
  return end != s && *end == '\0';
}

int Info(const flog::RunFiles& run) {
  flog::RunInfo info;
  std::string err;
  if (!flog::ReadRunInfo(run, &info, &err)) {
    std::fprintf(stderr, "strider-log: %s\n", err.c_str());
    return 1;
  }
  std::printf("run %s\n", run.dir.c_str());
  for (const auto& kv : info.schema.info)
    if (kv.first != "segment" && kv.first != "segment_start_s" && kv.first != "tier")
      std::printf("  %-16s %s\n", kv.first.c_str(), kv.second.c_str());
  std::map<std::string, std::uint64_t> records, stored;
  std::uint64_t bytes = 0, bad = 0, torn = 0, skipped = 0;
  std::printf("files:\n");
  double rate = std::atof(info.schema.Info("rate_hz", "1000").c_str());
  if (rate <= 0.0) rate = 1000.0;
  for (const auto& f : info.files) {
    std::uint64_t n = 0;
    for (const auto& r : f.records) {
      records[r.first] += r.second;
      n += r.second;
    }
    for (const auto& r : f.stored) stored[r.first] += r.second;
    bytes += f.report.bytes;
    bad += f.report.bad_blocks;
    torn += f.report.torn_tail_bytes;
    skipped += f.report.skipped_bytes;
    std::printf("  %-22s %-4s %10llu B %8llu records  t %.3f..%.3f s  %s%s\n",
                fs::path(f.path).filename().string().c_str(), f.tier.c_str(),
                static_cast<unsigned long long>(f.report.bytes), static_cast<unsigned long long>(n),
                static_cast<double>(f.first_cycle) / rate, static_cast<double>(f.last_cycle) / rate,
                !f.report.has_header ? "NO HEADER " : "",
                f.report.clean_end ? ("end: " + f.report.end_text).c_str() : "no end block (open or killed)");
    if (f.report.bad_blocks > 0 || f.report.torn_tail_bytes > 0 || f.report.resyncs > 0)
      std::printf("  %-22s      damaged: %llu bad block(s), %llu resync(s), torn tail %llu B, %llu B skipped\n", "",
                  static_cast<unsigned long long>(f.report.bad_blocks),
                  static_cast<unsigned long long>(f.report.resyncs),
                  static_cast<unsigned long long>(f.report.torn_tail_bytes),
                  static_cast<unsigned long long>(f.report.skipped_bytes));
  }
  std::printf("streams:\n");
  for (const auto& s : info.schema.streams)
    std::printf("  %-3u %-10s %5u B/record  %-6s %10llu records  %12llu B stored (%.1f B/record)  %zu fields\n",
                unsigned{s.id}, s.name.c_str(), s.record_size, s.rate.c_str(),
                static_cast<unsigned long long>(records[s.name]), static_cast<unsigned long long>(stored[s.name]),
                records[s.name] > 0 ? static_cast<double>(stored[s.name]) / static_cast<double>(records[s.name]) : 0.0,
                s.fields.size());
  std::printf("total %llu B in %zu file(s); %llu bad block(s), torn tails %llu B, %llu B skipped\n",
              static_cast<unsigned long long>(bytes), info.files.size(), static_cast<unsigned long long>(bad),
              static_cast<unsigned long long>(torn), static_cast<unsigned long long>(skipped));
  return 0;
}

int Runs(const std::string& root) {
  std::error_code ec;
  std::vector<fs::path> runs;
  for (const auto& e : fs::directory_iterator(root, ec))
    if (e.is_directory(ec) && !e.is_symlink(ec) && e.path().filename().string().rfind("run-", 0) == 0)
      runs.push_back(e.path());
  if (ec) {
    std::fprintf(stderr, "strider-log: %s: %s\n", root.c_str(), ec.message().c_str());
    return 1;
  }
  std::sort(runs.begin(), runs.end());
  const fs::path latest = fs::read_symlink(fs::path(root) / "latest", ec);
  for (const auto& r : runs) {
    std::uint64_t bytes = 0;
    int files = 0, faults = 0;
    bool clean = false;
    for (const auto& e : fs::directory_iterator(r, ec)) {
      if (e.path().extension() != ".sfl") continue;
      bytes += e.file_size(ec);
      ++files;
      if (e.path().filename().string().rfind("fault-", 0) == 0) ++faults;
    }
    flog::RunFiles rf;
    std::string err;
    if (flog::RunFiles::Find(r.string(), &rf, &err) && !rf.log.empty()) {
      flog::LogFile lf;
      if (lf.Open(rf.log.back(), &err)) clean = lf.report().clean_end && lf.report().end_text.rfind("closed", 0) == 0;
    }
    std::printf("%s  %3d file(s) %12llu B  %s%s%s\n", r.filename().string().c_str(), files,
                static_cast<unsigned long long>(bytes), clean ? "ended cleanly" : "did not end cleanly",
                faults > 0 ? ", fault window(s)" : "", r.filename() == latest ? "  <- latest" : "");
  }
  return 0;
}

int Main(int argc, char** argv) {
  if (argc < 2) return Usage(nullptr);
  const std::string cmd = argv[1];
  if (cmd == "-h" || cmd == "--help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (argc < 3) return Usage("missing PATH");
  const std::string path = argv[2];
  std::string view = "log", out;
  double from = -1e300, to = 1e300;
  bool have_from = false, have_to = false;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return Usage(("'" + a + "' needs a value").c_str());
    if (a == "--stream") view = argv[++i];
    else if (a == "-o" || a == "--out") out = argv[++i];
    else if (a == "--from" && Number(argv[i + 1], &from)) have_from = true, ++i;
    else if (a == "--to" && Number(argv[i + 1], &to)) have_to = true, ++i;
    else return Usage(("unknown or malformed option '" + a + "'").c_str());
  }
  if (cmd == "runs") return Runs(path);
  flog::RunFiles run;
  std::string err;
  if (!flog::RunFiles::Find(path, &run, &err)) {
    std::fprintf(stderr, "strider-log: %s\n", err.c_str());
    return 1;
  }
  if (cmd == "info") return Info(run);
  if (cmd == "events") {
    const long long n = flog::WriteEvents(run, stdout, &err);
    if (n < 0) std::fprintf(stderr, "strider-log: %s\n", err.c_str());
    return n < 0 ? 1 : 0;
  }
  if (cmd == "csv") {
    std::FILE* f = out.empty() ? stdout : std::fopen(out.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "strider-log: %s: %s\n", out.c_str(), std::strerror(errno));
      return 1;
    }
    flog::CsvOptions o;
    o.view = view;
    o.from_s = from;
    o.to_s = to;
    const long long rows = flog::WriteCsv(run, o, f, &err);
    const bool closed = f == stdout ? std::fflush(f) == 0 : std::fclose(f) == 0;
    if (rows < 0 || !closed) {
      std::fprintf(stderr, "strider-log: csv: %s\n", rows < 0 ? err.c_str() : "write failed");
      return 1;
    }
    if (!out.empty()) std::fprintf(stderr, "strider-log: %lld rows -> %s\n", rows, out.c_str());
    return 0;
  }
  if (cmd == "cut") {
    if (!have_from || !have_to || out.empty()) return Usage("cut needs --from, --to and -o");
    const long long n = flog::Cut(run, from, to, out, &err);
    if (n < 0) {
      std::fprintf(stderr, "strider-log: cut: %s\n", err.c_str());
      return 1;
    }
    std::fprintf(stderr, "strider-log: %lld records in [%g, %g] s -> %s\n", n, from, to, out.c_str());
    return 0;
  }
  return Usage(("unknown command '" + cmd + "'").c_str());
}

}  // namespace

int main(int argc, char** argv) { return Main(argc, argv); }
