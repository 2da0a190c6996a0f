rad_module(viewer
  src/baked_solution.cpp
  src/display_mesh.cpp
  src/solution_io.cpp
  src/tone_map.cpp
  src/render.cpp
  src/image_io.cpp
  src/export_ply.cpp
  src/view.cpp
  src/vtk_support.cpp
  src/x_display.cpp
  src/plot.cpp
  src/lightmap.cpp)
# This VTK build renders through GLX only; x_display.cpp shares one X connection.
find_package(X11 REQUIRED)
target_link_libraries(rad_viewer PUBLIC rad::solver PRIVATE ${VTK_LIBRARIES} OpenImageIO::OpenImageIO X11::X11)
# The lightmap atlas packer: stb_rect_pack from Debian's libstb-dev (pkg-config stb).
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
target_link_libraries(rad_viewer PRIVATE PkgConfig::STB)
vtk_module_autoinit(TARGETS rad_viewer MODULES ${VTK_LIBRARIES})
