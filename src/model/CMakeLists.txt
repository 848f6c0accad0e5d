# Constitutive model, fits and flow-state diagram (docs/model.md). Independent of the engine.
jamflow_add_module(NAME model
  SOURCES constitutive.cpp nlls.cpp flow_table.cpp fitting.cpp diagram.cpp fit_json.cpp commands.cpp
  DEPS PkgConfig::GSL nlohmann_json::nlohmann_json fmt::fmt)
