jamflow_add_module(NAME dynamics SOURCES domain.cpp velocity_solver.cpp integrator.cpp
                   DEPS jamflow::hydro jamflow::stress jamflow::pairs jamflow::parallel jamflow::neighbour)
