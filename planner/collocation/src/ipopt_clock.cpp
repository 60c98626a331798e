// getrusage for the process, cheap inside an IpoptClockScope. See ipopt_clock.hpp.
#include "ipopt_clock.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstring>
#include <ctime>

namespace omniplan {
namespace {
thread_local int clock_scopes = 0;
}  // namespace

IpoptClockScope::IpoptClockScope() {
  ++clock_scopes;
}
IpoptClockScope::~IpoptClockScope() {
  --clock_scopes;
}
bool ipoptClockActive() {
  return clock_scopes > 0;
}

}  // namespace omniplan

// Interposes libc's getrusage: the executable's definition is the one the dynamic linker binds
// libipopt's calls to.
extern "C" int getrusage(int who, struct rusage* usage) noexcept {
  if (who == RUSAGE_SELF && usage != nullptr && omniplan::ipoptClockActive()) {
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    std::memset(usage, 0, sizeof *usage);
    usage->ru_utime.tv_sec = now.tv_sec;
    usage->ru_utime.tv_usec = now.tv_nsec / 1000;
    return 0;
  }
  return static_cast<int>(syscall(SYS_getrusage, who, usage));
}
