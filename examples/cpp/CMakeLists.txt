# A program of your own on an installed omniplan:
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=<omniplan's install prefix>
#   cmake --build build-example && build-example/plan_and_track <prefix>/share/omniplan/maps/open_field.json
cmake_minimum_required(VERSION 3.20)
project(omniplan_plan_and_track LANGUAGES CXX)
find_package(omniplan 0.1 REQUIRED)
add_executable(plan_and_track plan_and_track.cpp)
# omniplan::ipopt_clock: Ipopt's timers on the cheap clock, as the omniplan program has them.
target_link_libraries(plan_and_track PRIVATE omniplan::planner omniplan::ipopt_clock)
target_compile_features(plan_and_track PRIVATE cxx_std_17)
