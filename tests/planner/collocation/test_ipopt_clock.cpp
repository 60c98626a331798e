// Ipopt's timers on the cheap clock (ipopt_clock.hpp): getrusage answers from the monotonic
// clock inside a scope on its thread only, libc's answer everywhere else, and Ipopt's
// max_cpu_time then counts a solve's wall-clock seconds.
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <ctime>
#include <thread>

#include "collocation_problem.hpp"
#include "ipopt_clock.hpp"
#include "test_collocation_support.hpp"

using namespace omniplan;

namespace {

double seconds(const timeval& t) {
  return double(t.tv_sec) + 1e-6 * double(t.tv_usec);
}

double monotonicSeconds() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return double(now.tv_sec) + 1e-9 * double(now.tv_nsec);
}

}  // namespace

TEST_CASE("Ipopt clock: getrusage reads the monotonic clock inside a scope, the kernel outside",
          "[planner][collocation][clock]") {
  rusage usage{};
  REQUIRE_FALSE(ipoptClockActive());
  {
    const IpoptClockScope scope;
    CHECK(ipoptClockActive());
    const double before = monotonicSeconds();
    REQUIRE(getrusage(RUSAGE_SELF, &usage) == 0);
    const double after = monotonicSeconds();
    CHECK(seconds(usage.ru_utime) >= before - 1e-6);
    CHECK(seconds(usage.ru_utime) <= after + 1e-6);
    CHECK(seconds(usage.ru_stime) == 0);
    {
      const IpoptClockScope nested;
      CHECK(ipoptClockActive());
    }
    CHECK(ipoptClockActive());
    // Another thread is outside the scope: the kernel's process CPU time there, far below the
    // monotonic clock (seconds since boot).
    double other_thread = -1;
    std::thread([&] {
      rusage u{};
      if (getrusage(RUSAGE_SELF, &u) == 0) other_thread = seconds(u.ru_utime);
    }).join();
    CHECK(other_thread >= 0);
    CHECK(other_thread < 0.5 * before);
    // Only RUSAGE_SELF is redirected.
    rusage children{};
    CHECK(getrusage(RUSAGE_CHILDREN, &children) == 0);
    CHECK(seconds(children.ru_utime) < 0.5 * before);
  }
  CHECK_FALSE(ipoptClockActive());
  // Outside: what the system call says (user time only grows; compare with it around ours).
  rusage kernel_before{}, kernel_after{};
  REQUIRE(syscall(SYS_getrusage, RUSAGE_SELF, &kernel_before) == 0);
  REQUIRE(getrusage(RUSAGE_SELF, &usage) == 0);
  REQUIRE(syscall(SYS_getrusage, RUSAGE_SELF, &kernel_after) == 0);
  CHECK(seconds(usage.ru_utime) >= seconds(kernel_before.ru_utime));
  CHECK(seconds(usage.ru_utime) <= seconds(kernel_after.ru_utime));
  CHECK(usage.ru_maxrss >= kernel_before.ru_maxrss);
  CHECK(getrusage(12345, &usage) == -1);  // an invalid `who`: the kernel's EINVAL, as libc
}

TEST_CASE("Ipopt clock: max_cpu_time stops a solve by wall-clock seconds",
          "[planner][collocation][clock]") {
  // Every iteration sleeps 30 ms (no CPU time): with the kernel's CPU time the solve would run
  // to its end; on the solve's clock it stops after about 0.2 s.
  const Map map = test::collocationTestMap(true, true);
  CollocationSetup setup;
  setup.interval_fractions = std::vector<double>(10, 0.1);
  setup.goal_theta = map.goal.theta;
  IpoptSettings slow;
  slow.max_cpu_time = 0.2;
  int iterations = 0;
  slow.on_iteration = [&](int, double, double) {
    ++iterations;
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  };
  const CollocationSolution stopped =
      solveCollocation(map, setup, test::straightGuess(map, 10, 3.0), slow);
  CHECK(stopped.status == SolveStatus::kTimeLimit);
  CHECK(stopped.ipopt_status == "Maximum_CpuTime_Exceeded");
  CHECK(iterations >= 2);
  CHECK(iterations <= 12);
  CHECK(stopped.solve_time >= 0.2);
  // The same solve without the limit runs to its answer, in more iterations than the cut one.
  IpoptSettings free = slow;
  free.max_cpu_time = 60;
  free.on_iteration = [&](int, double, double) { ++iterations; };
  iterations = 0;
  const CollocationSolution solved =
      solveCollocation(map, setup, test::straightGuess(map, 10, 3.0), free);
  CHECK(solved.solved());
  CHECK(solved.iterations > stopped.iterations);
}
