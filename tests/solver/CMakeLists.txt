# Solver tests: scenes are built by hand (tests/support/hand_scene.h), so these run
# without the loaders or the meshing implementation.
rad_test(test_solver
  SOURCES
    test_point_to_polygon.cpp
    test_sampling.cpp
    test_form_factor.cpp
    test_closed_forms.cpp
    test_hemicube.cpp
    test_hard_cases.cpp
    test_diagnostics.cpp
    test_solve.cpp
    test_solvers.cpp
    test_reference.cpp
    test_closed_scenes.cpp
    test_occluded_quadrature.cpp
    test_pair_estimator.cpp
    test_hierarchical.cpp
    test_node_tree.cpp
    test_spot_light.cpp
    test_luminaire.cpp
    test_grid.cpp
  LIBS rad::solver)
# test_sampling.cpp checks the internal sample pattern (solver/src/sampling.h).
target_include_directories(test_solver PRIVATE ${PROJECT_SOURCE_DIR}/solver/src)
