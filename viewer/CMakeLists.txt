rad_module(viewer
  src/render.cpp
  src/view.cpp
  src/x_display.cpp
  src/plot.cpp)
# This VTK build renders through GLX only; x_display.cpp shares one X connection.
find_package(X11 REQUIRED)
target_link_libraries(rad_viewer PUBLIC rad::io PRIVATE ${VTK_LIBRARIES} X11::X11)
# vtk_support.h (BakedSolution <-> VTK) is io's private header, shared with the viewer.
target_include_directories(rad_viewer PRIVATE ${PROJECT_SOURCE_DIR}/io/src)
vtk_module_autoinit(TARGETS rad_viewer MODULES ${VTK_LIBRARIES})
