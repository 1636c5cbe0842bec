// SPDX-License-Identifier: MIT
// libFuzzer target: the flight log reader (firmware/loaders/flight_log.cpp) on arbitrary bytes, seeded with real
// logs strider-sim wrote (run_fuzz.sh flog). Every path a log off a robot takes: the block scan (magic, CRCs, resync,
// torn tail), the header's schema text, decoding every data block (raw and deflate + un-shuffle + XOR), every field
// of every record (Value / IntValue / Text), and through a file on disk RunFiles::Find, ReadRunInfo, WriteCsv (log,
// timing and every stream), WriteEvents and Cut, one of them per input (whose output must read back). No crash (ASan/UBSan), no hang
// (-timeout), no unbounded allocation (-rss_limit_mb / -malloc_limit_mb); a refusal must say why (a non-empty
// error), else the harness traps.
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "firmware/loaders/flight_log.hpp"

namespace flog = strider::firmware::flog;

namespace {

void Require(bool ok) {
  if (!ok) __builtin_trap();
}

std::FILE* DevNull() {
  static std::FILE* f = std::fopen("/dev/null", "w");
  return f;
}

/// A scratch directory of this process under $TMPDIR (run_fuzz.sh points it into its work directory).
const std::string& Dir() {
  static const std::string d = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string p = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/fuzz_flight_log_" +
                    std::to_string(::getpid());
    Require(::mkdir(p.c_str(), 0755) == 0 || errno == EEXIST);
    return p;
  }();
  return d;
}

volatile double g_sink = 0.0;

void ReadRecords(const flog::LogFile& f) {
  std::vector<std::uint8_t> buf;
  for (const flog::BlockRef& b : f.blocks()) {
    std::string err;
    if (!f.Decode(b, &buf, &err)) {
      Require(!err.empty());
      continue;
    }
    const flog::StreamSchema* st = f.schema().Stream(b.h.stream);
    Require(st != nullptr && buf.size() == std::size_t{b.h.count} * st->record_size);
    for (std::uint32_t r = 0; r < b.h.count; ++r) {
      const std::uint8_t* rec = buf.data() + std::size_t{r} * st->record_size;
      for (const flog::Field& fl : st->fields) {
        if (fl.type == flog::FieldType::kChar) {
          Require(flog::Text(fl, rec).size() <= fl.count);
          continue;
        }
        for (std::uint32_t i = 0; i < fl.count && i < 64; ++i)
          g_sink = g_sink + flog::Value(fl, rec, i) + static_cast<double>(flog::IntValue(fl, rec, i));
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  flog::LogFile f;
  std::string err;
  if (!f.OpenBytes(bytes, &err)) {
    Require(!err.empty());
    return 0;
  }
  const flog::ScanReport& rep = f.report();
  Require(rep.has_header && rep.bytes == size && rep.skipped_bytes <= size && rep.torn_tail_bytes <= size);
  ReadRecords(f);

  // The run API reads files: the input as a run of one file.
  const std::string path = Dir() + "/log-000000.sfl";
  {
    std::FILE* o = std::fopen(path.c_str(), "wb");
    Require(o != nullptr && std::fwrite(bytes.data(), 1, bytes.size(), o) == bytes.size() && std::fclose(o) == 0);
  }
  flog::RunFiles run;
  if (!flog::RunFiles::Find(path, &run, &err)) {
    Require(!err.empty());
    return 0;
  }
  // One of the run-level readers per input (each reopens and rescans the file; all of them per input would make
  // the target 5x slower): chosen by the input's size, so the mutations reach each.
  std::vector<std::string> views = {"log", "timing", "no_such_stream"};
  for (const flog::StreamSchema& s : f.schema().streams) views.push_back(s.name);
  err.clear();
  switch (size % 4) {
    case 0: {
      flog::RunInfo info;
      if (!flog::ReadRunInfo(run, &info, &err)) Require(!err.empty());
      if (flog::WriteEvents(run, DevNull(), &err) < 0) Require(!err.empty());
      break;
    }
    case 1:
    case 2: {
      flog::CsvOptions o;
      o.view = views[(size / 4) % views.size()];
      if (flog::WriteCsv(run, o, DevNull(), &err) < 0) Require(!err.empty());
      break;
    }
    default: {
      const std::string cut = Dir() + "/cut.sfl";
      const long long n = flog::Cut(run, -1e300, 1e300, cut, &err);
      if (n < 0) {
        Require(!err.empty());
      } else {
        flog::LogFile c;
        Require(c.Open(cut, &err));  // what Cut writes must read back
        Require(c.report().bad_blocks == 0);
      }
    }
  }
  return 0;
}
