# End-to-end tests of the `radiosity` binary (headless: render traces with Embree, no X).
rad_test(test_cli SOURCES cli_test.cpp solvers_test.cpp viewfactors_test.cpp bench_test.cpp reference_test.cpp scripting_test.cpp render_measure_test.cpp grid_test.cpp robustness_test.cpp LIBS rad::viewer OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
add_dependencies(test_cli radiosity)
target_compile_definitions(test_cli PRIVATE RAD_BINARY="$<TARGET_FILE:radiosity>")
# io::bake against the CLI's bake (rad/io/bake.h).
target_sources(test_cli PRIVATE bake_function_test.cpp)
