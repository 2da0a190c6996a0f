rad_module(solver
  src/point_to_polygon.cpp
  src/kernel_batch.cpp
  src/visibility.cpp
  src/patch_row.cpp
  src/pair_estimator.cpp
  src/hierarchical.cpp
  src/node_tree.cpp
  src/occlusion.cpp
  src/sampling.cpp
  src/form_factor_engine.cpp
  src/hemicube.cpp
  src/diagnostics.cpp
  src/view_factors.cpp
  src/progressive.cpp
  src/system.cpp
  src/matrix_solvers.cpp
  src/summary.cpp
  src/grid.cpp
  src/reference.cpp
  src/bake_settings.cpp)
target_link_libraries(rad_solver PUBLIC rad::meshing PRIVATE embree TBB::tbb Eigen3::Eigen)
# The vectorised kernel's square roots become vector instructions only without errno.
set_source_files_properties(src/kernel_batch.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
