rad_module(viewer
  src/baked_solution.cpp
  src/display_mesh.cpp
  src/solution_io.cpp
  src/tone_map.cpp
  src/render.cpp
  src/image_io.cpp
  src/export_ply.cpp
  src/exposure.cpp
  src/export_mesh.cpp
  src/export_obj.cpp
  src/export_gltf.cpp
  src/image_memory.cpp
  src/view.cpp
  src/vtk_support.cpp
  src/x_display.cpp
  src/plot.cpp)
# This VTK build renders through GLX only; x_display.cpp shares one X connection.
find_package(X11 REQUIRED)
# tinygltf (Debian's libtinygltf.so) writes glTF; private to export_gltf.cpp.
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYGLTF REQUIRED IMPORTED_TARGET tinygltf)
target_link_libraries(rad_viewer PUBLIC rad::solver PRIVATE ${VTK_LIBRARIES} OpenImageIO::OpenImageIO X11::X11 PkgConfig::TINYGLTF)
vtk_module_autoinit(TARGETS rad_viewer MODULES ${VTK_LIBRARIES})
