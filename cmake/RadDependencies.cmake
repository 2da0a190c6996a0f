# The six chosen dependencies plus helpers, all from Debian 12's packages.
find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(TBB REQUIRED CONFIG)
# CGAL 5.5 is header-only; don't let it pull in its own warnings/flags.
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL 5.5 REQUIRED CONFIG)
# CONFIG: CGAL ships a FindOpenMesh.cmake that would shadow OpenMesh's own config.
find_package(OpenMesh REQUIRED CONFIG)
find_package(embree 3.13 REQUIRED CONFIG)
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel CommonMisc IOXML
  RenderingCore RenderingOpenGL2 RenderingUI InteractionStyle
  ChartsCore ViewsContext2D RenderingContextOpenGL2)
# The independent glTF/OBJ and PLY readers the export tests check with: found here (their
# dependencies' imported targets must live at the top), linked by the tests only.
set(RAD_VTK_LIBRARIES ${VTK_LIBRARIES})
find_package(VTK 9.1 REQUIRED COMPONENTS IOGeometry IOPLY IOImport)
set(VTK_LIBRARIES ${RAD_VTK_LIBRARIES})
find_package(OpenImageIO REQUIRED CONFIG)
find_package(tomlplusplus REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)

if(NOT TARGET OpenMesh::OpenMeshCore)
  # OpenMesh 9's config defines plain targets.
  add_library(OpenMesh::OpenMeshCore INTERFACE IMPORTED)
  target_link_libraries(OpenMesh::OpenMeshCore INTERFACE OpenMeshCore)
endif()
