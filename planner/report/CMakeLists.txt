omniplan_stage_library(report PUBLIC omniplan::core omniplan::profile PRIVATE fmt::fmt PNG::PNG)
