// SPDX-License-Identifier: MIT
#include "firmware/loaders/cli.hpp"

#include <signal.h>

#include <cerrno>
#include <cstdio>
#include <exception>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "control/core/status.hpp"

namespace strider::firmware {
namespace {
std::string Num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}
}  // namespace

Cli::Cli(std::string program, std::string summary) : program_(std::move(program)), summary_(std::move(summary)) {}

void Cli::AddString(const std::string& flag, const std::string& meta, const std::string& help,
                    const std::string& fallback) {
  Flag f;
  f.kind = Kind::kString;
  f.meta = meta;
  f.help = help;
  f.value = fallback;
  order_.push_back(flag);
  flags_[flag] = f;
}

void Cli::AddDouble(const std::string& flag, double min, double max, const std::string& help, double fallback) {
  Flag f;
  f.kind = Kind::kDouble;
  f.meta = "X";
  f.help = help;
  f.min = min;
  f.max = max;
  f.value = Num(fallback);
  order_.push_back(flag);
  flags_[flag] = f;
}

void Cli::AddInt(const std::string& flag, std::int64_t min, std::int64_t max, const std::string& help,
                 std::int64_t fallback) {
  Flag f;
  f.kind = Kind::kInt;
  f.meta = "N";
  f.help = help;
  f.imin = min;
  f.imax = max;
  f.value = std::to_string(fallback);
  order_.push_back(flag);
  flags_[flag] = f;
}

void Cli::AddSwitch(const std::string& flag, const std::string& help) {
  Flag f;
  f.kind = Kind::kSwitch;
  f.help = help;
  order_.push_back(flag);
  flags_[flag] = f;
}

void Cli::AddChoice(const std::string& flag, const std::vector<std::string>& choices, const std::string& help,
                    const std::string& fallback) {
  Flag f;
  f.kind = Kind::kChoice;
  f.help = help;
  f.choices = choices;
  f.value = fallback;
  for (const auto& c : choices) f.meta += (f.meta.empty() ? "" : "|") + c;
  order_.push_back(flag);
  flags_[flag] = f;
}

std::string Cli::Usage() const {
  std::ostringstream os;
  os << "usage: " << program_ << " [options]\n" << summary_ << "\n\noptions:\n";
  for (const auto& name : order_) {
    const Flag& f = flags_.at(name);
    std::string left = "  " + name + (f.meta.empty() ? "" : " " + f.meta);
    if (left.size() < 28) left.resize(28, ' ');
    else left += "  ";
    os << left << f.help;
    if (f.kind == Kind::kDouble) os << " [" << Num(f.min) << ", " << Num(f.max) << "] (default " << f.value << ")";
    if (f.kind == Kind::kInt) os << " [" << f.imin << ", " << f.imax << "] (default " << f.value << ")";
    if ((f.kind == Kind::kString || f.kind == Kind::kChoice) && !f.value.empty()) os << " (default " << f.value << ")";
    os << "\n";
  }
  os << "  --help                    this text\n  --version                 version and build manifest\n";
  return os.str();
}

bool Cli::Parse(int argc, char** argv, const std::string& version_text) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << Usage();
      return false;
    }
    if (arg == "--version") {
      std::cout << version_text;
      return false;
    }
    std::string name = arg, value;
    bool inline_value = false;
    if (const auto eq = arg.find('='); eq != std::string::npos && arg.rfind("--", 0) == 0) {
      name = arg.substr(0, eq);
      value = arg.substr(eq + 1);
      inline_value = true;
    }
    const auto it = flags_.find(name);
    if (it == flags_.end()) throw UsageError{program_ + ": unknown option '" + arg + "' (see --help)"};
    Flag& f = it->second;
    if (f.kind == Kind::kSwitch) {
      if (inline_value) throw UsageError{program_ + ": " + name + " takes no value"};
      given_[name] = true;
      continue;
    }
    if (!inline_value) {
      if (i + 1 >= argc) throw UsageError{program_ + ": " + name + " needs a value (" + (f.meta.empty() ? "X" : f.meta) + ")"};
      value = argv[++i];
    }
    switch (f.kind) {
      case Kind::kDouble: {
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(value.c_str(), &end);
        if (value.empty() || *end != '\0' || errno != 0 || !std::isfinite(v) || v < f.min || v > f.max)
          throw UsageError{program_ + ": " + name + " must be a number in [" + Num(f.min) + ", " + Num(f.max) +
                           "] (got '" + value + "')"};
        break;
      }
      case Kind::kInt: {
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(value.c_str(), &end, 10);
        if (value.empty() || *end != '\0' || errno != 0 || v < f.imin || v > f.imax)
          throw UsageError{program_ + ": " + name + " must be an integer in [" + std::to_string(f.imin) + ", " +
                           std::to_string(f.imax) + "] (got '" + value + "')"};
        break;
      }
      case Kind::kChoice: {
        bool ok = false;
        for (const auto& c : f.choices) ok = ok || c == value;
        if (!ok) throw UsageError{program_ + ": " + name + " must be one of " + f.meta + " (got '" + value + "')"};
        break;
      }
      default:
        if (value.empty()) throw UsageError{program_ + ": " + name + " needs a non-empty value"};
        break;
    }
    f.value = value;
    given_[name] = true;
  }
  return true;
}

const Cli::Flag& Cli::Get(const std::string& flag) const {
  const auto it = flags_.find(flag);
  if (it == flags_.end()) throw std::logic_error("Cli: flag " + flag + " was not declared");
  return it->second;
}
const std::string& Cli::str(const std::string& flag) const { return Get(flag).value; }
double Cli::num(const std::string& flag) const { return std::strtod(Get(flag).value.c_str(), nullptr); }
std::int64_t Cli::integer(const std::string& flag) const { return std::strtoll(Get(flag).value.c_str(), nullptr, 10); }

int RunMain(const char* program, int (*fn)(int, char**), int argc, char** argv) noexcept {
  try {
    return fn(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s\n", e.message.c_str());
    return 2;
  } catch (const core::ConfigError& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 1;
  } catch (...) {
    std::fprintf(stderr, "%s: error: unknown exception\n", program);
    return 1;
  }
}

void InstallStopSignals(void (*on_stop)(int)) {
  struct sigaction sa {};
  sa.sa_handler = on_stop;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

}  // namespace strider::firmware
