# Scene files (TOML) -> typed jamflow::config::Scene; see docs/scene-keys.md.
jamflow_add_module(NAME config SOURCES scene.cpp range.cpp
                   DEPS PkgConfig::TOMLPP nlohmann_json::nlohmann_json)
