omniplan_stage_library(collocation PUBLIC omniplan::core PRIVATE PkgConfig::IPOPT fmt::fmt)

# omniplan::ipopt_clock: the program's getrusage, which answers Ipopt 3.11's always-on timers from
# the monotonic clock inside a solve (src/ipopt_clock.hpp, docs/planning.md "Ipopt's timers").
# An OBJECT library, so that the definition lands in the executable that links it directly
# (the omniplan program, the benchmarks, the clock's tests) and in no other program: a library
# user opts in by linking this target. Without it Ipopt's max_cpu_time counts process CPU time.
add_library(omniplan_ipopt_clock OBJECT clock_override/getrusage_override.cpp)
add_library(omniplan::ipopt_clock ALIAS omniplan_ipopt_clock)
set_target_properties(omniplan_ipopt_clock PROPERTIES EXPORT_NAME ipopt_clock)
target_include_directories(omniplan_ipopt_clock PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(omniplan_ipopt_clock PUBLIC omniplan::collocation PRIVATE omniplan_warnings)

# The MA27-convention adapter (src/kkt_factorization.hpp, src/ipopt_adapter.cpp) follows the
# calls of Ipopt 3.11.9's Ma27TSolverInterface (Debian 12's), and the clock above its timers.
set(OMNIPLAN_IPOPT_WRITTEN_FOR 3.11.9)
if(NOT IPOPT_VERSION VERSION_EQUAL OMNIPLAN_IPOPT_WRITTEN_FOR)
  message(WARNING "Ipopt ${IPOPT_VERSION} found; the ldlt adapter behind Ipopt's MA27 hook "
                  "(planner/collocation/src/kkt_factorization.hpp) was written against Ipopt "
                  "${OMNIPLAN_IPOPT_WRITTEN_FOR}: check it against this version's "
                  "Ma27TSolverInterface")
endif()
