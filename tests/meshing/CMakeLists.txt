rad_test(test_meshing
  SOURCES
    obj_loader_test.cpp
    toml_loader_test.cpp
    hierarchy_test.cpp
    polygon_triangulation_test.cpp
    mesh_formats_test.cpp
    reader_fuzz_test.cpp
  LIBS rad::meshing)
