# readPlanSummary (the plan --json reader) comes from omniplan::planner, beside its writer.
omniplan_stage_library(bench PUBLIC omniplan::core PRIVATE omniplan::planner ${OMPL_LIBRARIES} fmt::fmt)
target_include_directories(omniplan_bench SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
