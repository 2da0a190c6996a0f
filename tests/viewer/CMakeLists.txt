# Tests for the viewer module (binary test_viewer).
#
# Everything that needs no display is discovered as usual. The ViewerRender.* tests
# open an (offscreen) VTK window, which in this VTK build needs an X server: they are
# registered at run time only when DISPLAY is set, and the `ViewerRender` entry below
# runs them under xvfb-run. The 24-bit screen matters: xvfb-run's default is 8-bit,
# which has no GLX visual VTK accepts.
rad_test(test_viewer
  SOURCES
    test_tone_map.cpp
    test_baked_solution.cpp
    test_display_mesh.cpp
    test_solution_io.cpp
    test_export_ply.cpp
    test_image_io.cpp
    test_camera.cpp
    test_render.cpp
    test_trace.cpp
    test_trace_vs_vtk.cpp
    test_lightmap.cpp
    test_input_mesh_io.cpp
    test_export.cpp
    test_lightmap_gltf.cpp
    test_false_colour.cpp
    test_measure.cpp
    test_view_measure.cpp
    test_grid_output.cpp
  LIBS rad::viewer rad::render OpenImageIO::OpenImageIO)
# Independent readers for the exports (test_export.cpp): VTK's glTF/OBJ and PLY readers.
target_link_libraries(test_viewer PRIVATE VTK::IOGeometry VTK::IOPLY VTK::IOImport)
# White-box access to the VTK-free helpers of the window (view_controls.h).
target_include_directories(test_viewer PRIVATE ${PROJECT_SOURCE_DIR}/viewer/src ${PROJECT_SOURCE_DIR}/io/src)

find_program(RAD_XVFB_RUN xvfb-run)
if(RAD_XVFB_RUN)
  add_test(NAME ViewerRender
    COMMAND ${RAD_XVFB_RUN} -a -s "-screen 0 1280x1024x24"
            $<TARGET_FILE:test_viewer> --gtest_filter=ViewerRender.*)
  # Two xvfb-run -a starting at once can pick the same display number. A filter that
  # matches nothing (the tests not registered: no display after all) must not pass.
  set_tests_properties(ViewerRender PROPERTIES TIMEOUT 600 RESOURCE_LOCK xvfb
    FAIL_REGULAR_EXPRESSION "\\[  FAILED  \\];\\[==========\\] 0 tests from")
else()
  message(STATUS "xvfb-run not found: the ViewerRender tests run only where DISPLAY is set")
endif()
