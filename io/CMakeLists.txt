# Headless input/output of baked solutions: the .vtp solution file (VTK's XML I/O only, no
# rendering), the display mesh, exports, tone mapping, cameras and image files. No X11.
rad_module(io
  src/baked_solution.cpp
  src/display_mesh.cpp
  src/solution_io.cpp
  src/tone_map.cpp
  src/camera.cpp
  src/image_io.cpp
  src/export_ply.cpp
  src/exposure.cpp
  src/export_mesh.cpp
  src/export_obj.cpp
  src/export_gltf.cpp
  src/image_memory.cpp
  src/lightmap.cpp
  src/plot_svg.cpp
  src/vtk_support.cpp
  src/false_colour.cpp
  src/quantity.cpp
  src/camera_path.cpp
  src/grid_output.cpp)
target_link_libraries(rad_io PUBLIC rad::solver rad::meshing rad::core
  PRIVATE tomlplusplus::tomlplusplus VTK::IOXML VTK::CommonDataModel VTK::CommonMisc VTK::CommonCore ${CMAKE_DL_LIBS})
# The lightmap atlas packer: stb_rect_pack from Debian's libstb-dev (pkg-config stb).
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
target_link_libraries(rad_io PRIVATE PkgConfig::STB)
# tinygltf (Debian's libtinygltf.so) writes glTF; private to export_gltf.cpp.
pkg_check_modules(TINYGLTF REQUIRED IMPORTED_TARGET tinygltf)
target_link_libraries(rad_io PRIVATE PkgConfig::TINYGLTF)

# OpenImageIO behind a module opened on first use (image_io.cpp): linked into the binary,
# Debian's build would load ~260 shared libraries into every run.
add_library(rad_oiio MODULE src/oiio_module.cpp)
target_link_libraries(rad_oiio PRIVATE OpenImageIO::OpenImageIO rad_warnings rad_sanitize)
set_target_properties(rad_oiio PROPERTIES PREFIX "lib" OUTPUT_NAME "rad_oiio"
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/apps/radiosity)
target_compile_definitions(rad_io PRIVATE RAD_OIIO_MODULE_PATH="$<TARGET_FILE:rad_oiio>")
add_dependencies(rad_io rad_oiio)

# The bake as one call (rad/io/bake.h): the CLI's and the Python module's pipeline.
target_sources(rad_io PRIVATE src/bake.cpp)
