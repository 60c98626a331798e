omniplan_stage_library(collocation PUBLIC omniplan::core PRIVATE PkgConfig::IPOPT fmt::fmt)
