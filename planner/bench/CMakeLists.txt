omniplan_stage_library(bench PUBLIC omniplan::core PRIVATE omniplan::kinodynamic omniplan::report ${OMPL_LIBRARIES}
                       fmt::fmt)
target_include_directories(omniplan_bench SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
