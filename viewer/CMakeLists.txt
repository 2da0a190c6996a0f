rad_module(viewer
  src/baked_solution.cpp
  src/solution_io.cpp
  src/tone_map.cpp
  src/render.cpp
  src/image_io.cpp
  src/export_ply.cpp
  src/view.cpp)
target_link_libraries(rad_viewer PUBLIC rad::solver PRIVATE ${VTK_LIBRARIES} OpenImageIO::OpenImageIO)
vtk_module_autoinit(TARGETS rad_viewer MODULES ${VTK_LIBRARIES})
