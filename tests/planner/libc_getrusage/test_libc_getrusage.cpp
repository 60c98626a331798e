// A program that links omniplan::collocation but not omniplan::ipopt_clock keeps libc's
// getrusage: inside an IpoptClockScope, RUSAGE_SELF is still the process's usage as the system
// call reports it (the override would answer the monotonic clock, seconds since boot).
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstdio>

#include "ipopt_clock.hpp"

namespace {

double seconds(const timeval& t) {
  return double(t.tv_sec) + 1e-6 * double(t.tv_usec);
}

bool check(bool ok, const char* what) {
  if (!ok) std::fprintf(stderr, "test_libc_getrusage: %s\n", what);
  return ok;
}

}  // namespace

int main() {
  const omniplan::IpoptClockScope scope;
  if (!check(omniplan::ipoptClockActive(), "the scope is not active")) return 1;
  rusage before{}, usage{}, after{};
  if (!check(syscall(SYS_getrusage, RUSAGE_SELF, &before) == 0 &&
                 getrusage(RUSAGE_SELF, &usage) == 0 &&
                 syscall(SYS_getrusage, RUSAGE_SELF, &after) == 0,
             "getrusage failed"))
    return 1;
  bool ok = check(seconds(usage.ru_utime) >= seconds(before.ru_utime) &&
                      seconds(usage.ru_utime) <= seconds(after.ru_utime),
                  "ru_utime is outside the system call's bracket (the override answered?)");
  ok &= check(seconds(usage.ru_stime) >= seconds(before.ru_stime) &&
                  seconds(usage.ru_stime) <= seconds(after.ru_stime),
              "ru_stime is outside the system call's bracket");
  ok &= check(usage.ru_maxrss > 0 && usage.ru_maxrss >= before.ru_maxrss,
              "ru_maxrss is not the process's");
  return ok ? 0 : 1;
}
