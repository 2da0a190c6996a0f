find_package(benchmark REQUIRED CONFIG)
# bench_bake: form-factor rows and whole solves on the bundled Cornell box.
add_executable(bench_bake bench_bake.cpp)
target_link_libraries(bench_bake PRIVATE rad::solver rad::meshing benchmark::benchmark rad_warnings)
target_compile_definitions(bench_bake PRIVATE RAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
