omniplan_stage_library(core PUBLIC omniplan::constraints PRIVATE fmt::fmt PNG::PNG)
