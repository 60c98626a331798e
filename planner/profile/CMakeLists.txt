omniplan_stage_library(profile PUBLIC omniplan::core)
