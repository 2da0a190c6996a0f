rad_module(meshing
  src/scene.cpp
  src/loader_common.cpp
  src/polygon_geometry.cpp
  src/obj_loader.cpp
  src/toml_loader.cpp
  src/triangulate.cpp
  src/polygon_triangulation.cpp
  src/contacts.cpp
  src/hierarchy.cpp
  src/probe_points.cpp)
target_link_libraries(rad_meshing PUBLIC rad::core PRIVATE CGAL::CGAL OpenMesh::OpenMeshCore tomlplusplus::tomlplusplus)
