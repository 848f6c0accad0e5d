jamflow_add_module(NAME simulation SOURCES statistics.cpp autocorrelation.cpp flow_state.cpp checkpoint.cpp continuation.cpp solver_options.cpp model_from_scene.cpp fault_injection.cpp run.cpp
                   DEPS jamflow::dynamics jamflow::io jamflow::config jamflow::particles fmt::fmt
                        nlohmann_json::nlohmann_json)
