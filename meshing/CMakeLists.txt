rad_module(meshing
  src/atomic_file.cpp
  src/scene.cpp
  src/loader_common.cpp
  src/polygon_geometry.cpp
  src/obj_loader.cpp
  src/toml_loader.cpp
  src/triangulate.cpp
  src/contacts.cpp
  src/hierarchy.cpp
  src/probe_points.cpp
  src/mesh_common.cpp
  src/gltf_loader.cpp
  src/ply_loader.cpp
  src/stl_loader.cpp)
target_link_libraries(rad_meshing PRIVATE CGAL::CGAL OpenMesh::OpenMeshCore tomlplusplus::tomlplusplus)
# glTF via Debian's libtinygltf-dev (no CMake config; the header and one library).
find_library(TINYGLTF_LIBRARY tinygltf REQUIRED)
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
target_include_directories(rad_meshing PRIVATE ${TINYGLTF_INCLUDE_DIR})
target_link_libraries(rad_meshing PRIVATE ${TINYGLTF_LIBRARY})
