rad_module(meshing
  src/scene.cpp
  src/luminaire.cpp
  src/loader_common.cpp
  src/polygon_geometry.cpp
  src/obj_loader.cpp
  src/toml_loader.cpp
  src/triangulate.cpp
  src/polygon_triangulation.cpp
  src/contacts.cpp
  src/hierarchy.cpp
  src/probe_points.cpp
  src/grid_loader.cpp
  src/mesh_common.cpp
  src/gltf_loader.cpp
  src/ply_loader.cpp
  src/stl_loader.cpp)
target_link_libraries(rad_meshing PUBLIC rad::core PRIVATE CGAL::CGAL OpenMesh::OpenMeshCore tomlplusplus::tomlplusplus)
# tinygltf (Debian's libtinygltf.so) reads glTF; private to gltf_loader.cpp.
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYGLTF REQUIRED IMPORTED_TARGET tinygltf)
target_link_libraries(rad_meshing PRIVATE PkgConfig::TINYGLTF)
