// The scope bookkeeping of the cheap clock; the getrusage that reads it is
// planner/collocation/clock_override/getrusage_override.cpp (omniplan::ipopt_clock).
#include "ipopt_clock.hpp"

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
