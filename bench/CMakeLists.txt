find_package(benchmark REQUIRED CONFIG)
# bench_bake: form-factor rows and whole solves on the bundled Cornell box.
add_executable(bench_bake bench_bake.cpp)
target_link_libraries(bench_bake PRIVATE rad::solver rad::meshing benchmark::benchmark rad_warnings)
target_compile_definitions(bench_bake PRIVATE RAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# bench_form_factors: form-factor rows (ray cast, hemicube) against raw Embree occlusion
# on the same scene; links embree directly for the raw baseline.
add_executable(bench_form_factors bench_form_factors.cpp)
target_link_libraries(bench_form_factors PRIVATE rad::solver rad::meshing embree TBB::tbb benchmark::benchmark rad_warnings)
# (and solver/src for the internal kernels.h of the kernel benchmarks)
target_include_directories(bench_form_factors PRIVATE ${PROJECT_SOURCE_DIR}/tests/support
                                                      ${PROJECT_SOURCE_DIR}/solver/src)
target_compile_definitions(bench_form_factors PRIVATE RAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# bench_solvers: time to accuracy of the four solvers on the Cornell box (a plain main).
add_executable(bench_solvers bench_solvers.cpp)
target_link_libraries(bench_solvers PRIVATE rad::solver rad::meshing rad_warnings)
target_compile_definitions(bench_solvers PRIVATE RAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# bench_reference: the path-traced reference on the Cornell box (issue 10's 15-minute
# target) and its furnace statistics over many seeds.
add_executable(bench_reference bench_reference.cpp)
target_link_libraries(bench_reference PRIVATE rad::solver rad::meshing benchmark::benchmark rad_warnings)
target_include_directories(bench_reference PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(bench_reference PRIVATE RAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# bench_render: the headless ray-traced picture of the Cornell box, and (under X) VTK's.
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE rad::render rad::viewer rad::solver rad::meshing benchmark::benchmark rad_warnings)
target_compile_definitions(bench_render PRIVATE RAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
