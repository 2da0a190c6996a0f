add_executable(radiosity main.cpp bench_command.cpp reference_command.cpp viewfactors_command.cpp cli_common.cpp)
target_link_libraries(radiosity PRIVATE rad::viewer rad::solver rad::meshing CLI11::CLI11 rad_warnings)
