# The CLI. `radiosity` links only headless libraries (no VTK rendering, no X11, no
# OpenImageIO: images go through io's module, opened when one is written), so that every
# subcommand starts at once; the window is its own program, radiosity-view, which
# `radiosity view` runs.
add_executable(radiosity main.cpp bake_command.cpp render_command.cpp export_command.cpp view_command.cpp
  bench_command.cpp reference_command.cpp viewfactors_command.cpp cli_common.cpp)
target_link_libraries(radiosity PRIVATE rad::render rad::io rad::solver rad::meshing rad::core CLI11::CLI11
  nlohmann_json::nlohmann_json rad_warnings)
target_compile_definitions(radiosity PRIVATE RAD_VIEW_BINARY="$<TARGET_FILE:radiosity-view>")
add_dependencies(radiosity radiosity-view rad_oiio)

add_executable(radiosity-view ../radiosity-view/main.cpp cli_common.cpp)
target_link_libraries(radiosity-view PRIVATE rad::viewer rad::io rad::solver CLI11::CLI11 rad_warnings)
