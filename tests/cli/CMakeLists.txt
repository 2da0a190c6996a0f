# End-to-end tests of the `radiosity` binary. `radiosity render` re-runs itself under
# xvfb-run when there is no display; RESOURCE_LOCK keeps two Xvfb servers from racing
# for the same display number under `ctest -j`.
rad_test(test_cli SOURCES cli_test.cpp solvers_test.cpp viewfactors_test.cpp bench_test.cpp reference_test.cpp LIBS rad::viewer OpenImageIO::OpenImageIO PROPERTIES RESOURCE_LOCK xvfb)
add_dependencies(test_cli radiosity)
target_compile_definitions(test_cli PRIVATE RAD_BINARY="$<TARGET_FILE:radiosity>")
