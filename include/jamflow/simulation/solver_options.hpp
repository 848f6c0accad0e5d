#pragma once
// The scene's [solver] section mapped onto the mobility solver's options, once
// (docs/solver.md, "Defaults": the defaults live in hydro::SolverOptions; the scene's equal them,
// tests/simulation/test_solver_fallback.cpp checks it).
#include "jamflow/config/scene.hpp"
#include "jamflow/hydro/solver_options.hpp"

namespace jamflow::simulation {

hydro::SolverOptions solver_options(const config::Scene::Solver& solver);

}  // namespace jamflow::simulation
