omniplan_stage_library(kinodynamic PUBLIC omniplan::core PRIVATE ${OMPL_LIBRARIES} fmt::fmt)
target_include_directories(omniplan_kinodynamic SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
