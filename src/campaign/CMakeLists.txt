# Campaigns: parameter sweeps of `jamflow run`, local worker pool, cluster job scripts
# (docs/campaigns.md), and the boundary search whose probes go through the same runner
# (docs/boundary.md).
jamflow_add_module(NAME campaign
  SOURCES spec.cpp runner.cpp templates.cpp campaign.cpp boundary_search.cpp boundary.cpp
  DEPS jamflow::config jamflow::io jamflow::model jamflow::simulation PkgConfig::TOMLPP nlohmann_json::nlohmann_json)
target_compile_definitions(jamflow_campaign PRIVATE
  JAMFLOW_PYTHON_DEFAULT="${JAMFLOW_PYTHON}"
  JAMFLOW_DATA_RELDIR="${JAMFLOW_DATA_RELDIR}")  # tools/ and job-templates/, relative to the executable
