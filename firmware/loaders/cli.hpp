// SPDX-License-Identifier: MIT
// Command-line flags shared by the executables (../shared/DESIGN.md §2): typed, range-checked, with --help.
// Bad input -> one message naming the flag and the allowed range, exit code 2, nothing started.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace strider::firmware {

/// Thrown for bad command lines; main() prints what() and exits with code 2.
struct UsageError {
  std::string message;
};

/// Runs `fn` as a program's main(): UsageError -> its message, exit 2; core::ConfigError (bad file or value) ->
/// "<program>: <what>", exit 2; any other exception -> "<program>: error: <what>", exit 1.
int RunMain(const char* program, int (*fn)(int, char**), int argc, char** argv) noexcept;

/// SIGTERM and SIGINT call `on_stop` (which must be async-signal-safe: set a flag); SIGPIPE is ignored, so a closed
/// peer socket is an error return, not the end of the process. @rt init-only
void InstallStopSignals(void (*on_stop)(int));

class Cli {
 public:
  Cli(std::string program, std::string summary);

  void AddString(const std::string& flag, const std::string& meta, const std::string& help,
                 const std::string& fallback = "");
  void AddDouble(const std::string& flag, double min, double max, const std::string& help, double fallback);
  void AddInt(const std::string& flag, std::int64_t min, std::int64_t max, const std::string& help,
              std::int64_t fallback);
  void AddSwitch(const std::string& flag, const std::string& help);
  /// A string flag restricted to `choices`.
  void AddChoice(const std::string& flag, const std::vector<std::string>& choices, const std::string& help,
                 const std::string& fallback);

  /// Parses argv. Returns false when --help or --version was handled (the caller exits 0).
  /// @throws UsageError
  bool Parse(int argc, char** argv, const std::string& version_text);

  bool given(const std::string& flag) const { return given_.count(flag) != 0; }
  const std::string& str(const std::string& flag) const;
  double num(const std::string& flag) const;
  std::int64_t integer(const std::string& flag) const;
  bool on(const std::string& flag) const { return given(flag); }
  std::string Usage() const;

 private:
  enum class Kind { kString, kDouble, kInt, kSwitch, kChoice };
  struct Flag {
    Kind kind = Kind::kString;
    std::string meta, help, value;
    double min = 0, max = 0;
    std::int64_t imin = 0, imax = 0;
    std::vector<std::string> choices;
  };
  const Flag& Get(const std::string& flag) const;

  std::string program_, summary_;
  std::vector<std::string> order_;
  std::map<std::string, Flag> flags_;
  std::map<std::string, bool> given_;
};

}  // namespace strider::firmware
