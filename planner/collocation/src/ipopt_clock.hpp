#pragma once
// A cheap clock for Ipopt's own timers, on the thread that runs a solve.
//
// Ipopt 3.11 times every task it does (about 250 per iteration: each callback, each linear solve,
// each quality-function evaluation) with CpuTime() and SysTime(), two getrusage(RUSAGE_SELF)
// system calls per start and per stop; the option that turns this off (timing_statistics) came
// with Ipopt 3.14. On the 2-core VM we measure on, those calls were 19 % of a refinement (perf,
// pillar). A program that links omniplan::ipopt_clock (the omniplan program, the benchmarks;
// clock_override/getrusage_override.cpp) defines getrusage for the process: inside an
// IpoptClockScope it answers on that thread from CLOCK_MONOTONIC (vDSO, no system call):
// ru_utime = the monotonic clock, everything else 0. Everywhere else, and for RUSAGE_CHILDREN /
// RUSAGE_THREAD, it is the system call, exactly as libc's. omniplan::collocation alone keeps
// libc's getrusage: a scope then changes nothing.
//
// So during a solve, Ipopt's "CPU time", and with it its max_cpu_time, counts wall-clock
// seconds of this solve, which is what the refinement's time limit means anyway (before, with
// `plan --jobs 2`, the process CPU time of both threads counted against each solve's limit).
// Without the override it counts the process's CPU time again. Ipopt's "wall-clock" timers
// (WallclockTime, gettimeofday) are untouched.

namespace omniplan {

// While one exists on a thread, getrusage(RUSAGE_SELF) on that thread reads the cheap clock.
// Nests; not copyable.
class IpoptClockScope {
 public:
  IpoptClockScope();
  ~IpoptClockScope();
  IpoptClockScope(const IpoptClockScope&) = delete;
  IpoptClockScope& operator=(const IpoptClockScope&) = delete;
};

// True on this thread inside an IpoptClockScope (tests).
bool ipoptClockActive();

}  // namespace omniplan
