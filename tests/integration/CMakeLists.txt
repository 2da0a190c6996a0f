# Whole-pipeline tests on the real Cornell box data: meshing + form factors + solver.
rad_test(test_integration SOURCES cornell_test.cpp contacts_test.cpp LIBS rad::solver rad::meshing)
