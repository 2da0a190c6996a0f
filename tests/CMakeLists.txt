find_package(GTest REQUIRED CONFIG)
include(GoogleTest)

# rad_test(NAME SOURCES ... LIBS ... [PROPERTIES ...]): one GoogleTest binary, its tests
# registered with CTest (extra PROPERTIES such as RESOURCE_LOCK apply to each test).
function(rad_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main rad_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
  target_compile_definitions(${name} PRIVATE
    RAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}" RAD_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/../data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ${T_PROPERTIES})
endfunction()

add_subdirectory(meshing)
add_subdirectory(solver)
add_subdirectory(viewer)
add_subdirectory(integration)
add_subdirectory(cli)
if(RAD_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# scripts/compare-viewfactors (a Python script): where python3 is installed.
find_program(RAD_PYTHON3 python3)
if(RAD_PYTHON3)
  add_test(NAME Scripts.CompareViewfactors
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/compare_viewfactors_test.sh
            ${PROJECT_SOURCE_DIR}/scripts/compare-viewfactors)
  set_tests_properties(Scripts.CompareViewfactors PROPERTIES FAIL_REGULAR_EXPRESSION "FAIL")
endif()
