omniplan_stage_library(planner PUBLIC omniplan::core omniplan::kinodynamic omniplan::collocation
                       omniplan::report PRIVATE fmt::fmt)
