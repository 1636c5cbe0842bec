// SPDX-License-Identifier: MIT
#include "firmware/runtime/rt_setup.hpp"

#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <sstream>

namespace strider::firmware {
namespace {

// Touches `bytes` of stack so that the pages are resident (and locked) before the loop runs.
__attribute__((noinline)) void PrefaultStack(std::size_t bytes) {
  volatile unsigned char* buf = static_cast<volatile unsigned char*>(__builtin_alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += 4096) buf[i] = 0;
  buf[bytes - 1] = 0;
}

void Note(std::string* errors, const char* what, int err) {
  *errors += std::string(what) + ": " + std::strerror(err) + "\n";
}

RtGrant Schedule(pthread_t thread, int priority, int cpu, RtGrant g) {
  if (priority > 0) {
    sched_param sp{};
    sp.sched_priority = priority;
    const int rc = pthread_setschedparam(thread, SCHED_FIFO, &sp);
    if (rc == 0) {
      int policy = 0;
      sched_param got{};
      pthread_getschedparam(thread, &policy, &got);
      g.fifo = policy == SCHED_FIFO;
      g.priority = got.sched_priority;
    } else {
      Note(&g.errors, "SCHED_FIFO", rc);
    }
  }
  if (cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(cpu), &set);
    const int rc = pthread_setaffinity_np(thread, sizeof(set), &set);
    if (rc == 0) {
      g.affinity = true;
      g.cpu = cpu;
    } else {
      Note(&g.errors, "CPU affinity", rc);
    }
  }
  return g;
}

}  // namespace

std::string RtGrant::Describe() const {
  std::ostringstream os;
  os << "memory locked: " << (memory_locked ? "yes" : "no") << ", SCHED_FIFO: "
     << (fifo ? "yes (priority " + std::to_string(priority) + ")" : std::string("no"))
     << ", CPU affinity: " << (affinity ? "cpu " + std::to_string(cpu) : std::string("no"))
     << ", stack prefaulted: " << (stack_prefaulted ? "yes" : "no");
  return os.str();
}

void TuneMalloc() {
  mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
  mallopt(M_TOP_PAD, 64 * 1024 * 1024);
}

RtGrant SetUpRealtimeThread(const RtRequest& request) {
  RtGrant g;
  if (request.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) g.memory_locked = true;
    else Note(&g.errors, "mlockall", errno);
  }
  if (request.prefault_stack_bytes > 0) {
    PrefaultStack(request.prefault_stack_bytes);
    g.stack_prefaulted = true;
  }
  return Schedule(pthread_self(), request.priority, request.cpu, g);
}

RtGrant SetUpWorkerThread(int priority, int cpu) { return Schedule(pthread_self(), priority, cpu, RtGrant{}); }

RtGrant SetUpThread(std::uint64_t native_handle, int priority, int cpu) {
  return Schedule(static_cast<pthread_t>(native_handle), priority, cpu, RtGrant{});
}

}  // namespace strider::firmware
