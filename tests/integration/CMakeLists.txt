# Whole-pipeline tests: meshing + form factors + solver (+ the display mesh), on the
# Cornell box data and on scenes built in the tests.
rad_test(test_integration SOURCES cornell_test.cpp contacts_test.cpp robust_input_test.cpp
  gltf_cornell_test.cpp ies_room_test.cpp
  LIBS rad::viewer rad::solver rad::meshing)
