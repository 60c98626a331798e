// getrusage for the program, cheap inside an IpoptClockScope (ipopt_clock.hpp). Only programs
// that link omniplan::ipopt_clock get it; everyone else keeps libc's.
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstring>
#include <ctime>

#include "ipopt_clock.hpp"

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
