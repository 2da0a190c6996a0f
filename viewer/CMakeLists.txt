rad_module(viewer
  src/render.cpp
  src/view.cpp
  src/x_display.cpp
  src/plot.cpp
  src/view_measure.cpp)
# This VTK build renders through GLX only; x_display.cpp shares one X connection.
find_package(X11 REQUIRED)
target_link_libraries(rad_viewer PUBLIC rad::io PRIVATE ${VTK_LIBRARIES} X11::X11)
# vtk_support.h (BakedSolution <-> VTK) is io's private header, shared with the viewer.
target_include_directories(rad_viewer PRIVATE ${PROJECT_SOURCE_DIR}/io/src)
# The window's legend (vtkScalarBarActor) and pick text (vtkTextActor), drawn with FreeType.
set(RAD_VIEWER_VTK_EXTRA VTK::RenderingAnnotation VTK::RenderingFreeType)
target_link_libraries(rad_viewer PRIVATE ${RAD_VIEWER_VTK_EXTRA})
vtk_module_autoinit(TARGETS rad_viewer MODULES ${VTK_LIBRARIES} ${RAD_VIEWER_VTK_EXTRA})
