rad_test(test_meshing
  SOURCES
    obj_loader_test.cpp
    atomic_file_test.cpp
    toml_loader_test.cpp
    hierarchy_test.cpp
    polygon_triangulation_test.cpp
    mesh_formats_test.cpp
    reader_fuzz_test.cpp
    luminaire_test.cpp
    merge_coplanar_test.cpp
    grid_loader_test.cpp
  LIBS rad::meshing)
# White-box access to the readers' shared helpers (mesh_common.h).
target_include_directories(test_meshing PRIVATE ${PROJECT_SOURCE_DIR}/meshing/src)
