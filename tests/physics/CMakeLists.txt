# "What must be shown" tests of the assembled physics (pairs + hydro + stress + dynamics::Domain).
# Every reference is independent: Jeffrey & Onishi (1984) formulas written in the test, or a serial
# brute-force assembly / dense Cholesky computed inside the test from the whole configuration.

jamflow_add_gtest(NAME test_physics_pair_resistance SOURCES test_pair_resistance.cpp
                  LIBS jamflow::hydro TIMEOUT 60)
jamflow_add_gtest(NAME test_physics_resistance_matrix
                  SOURCES test_resistance_matrix.cpp
                  LIBS jamflow::hydro jamflow::stress jamflow::particles jamflow::dynamics
                  RANKS 1 2 3 TIMEOUT 120)
jamflow_add_gtest(NAME test_physics_velocity_stress
                  SOURCES test_velocity_stress.cpp
                  LIBS jamflow::hydro jamflow::stress jamflow::particles jamflow::dynamics
                  RANKS 1 2 3 TIMEOUT 120)
jamflow_add_gtest(NAME test_physics_contact_history
                  SOURCES test_contact_history.cpp
                  LIBS jamflow::hydro jamflow::stress jamflow::particles jamflow::dynamics
                  RANKS 1 2 3 TIMEOUT 120)
# Bitwise symmetry of R_FU (the physics issue); a rounding asymmetry in the translation
# block (found by this test) was fixed by bracketing n_k n_l in put_translation.
jamflow_add_gtest(NAME test_physics_exact_symmetry
                  SOURCES test_exact_symmetry.cpp
                  LIBS jamflow::hydro jamflow::stress jamflow::particles jamflow::dynamics
                  RANKS 1 2 3 TIMEOUT 120)
