# The Python module: _radiosity (pybind11) inside the `radiosity` package. The build tree
# gets the package at ${PROJECT_BINARY_DIR}/python/radiosity, so that
#   PYTHONPATH=build/release/python python3 -c "import radiosity"
# works from the repository root; setup.py builds this target and copies the same files.

# An extension module is a shared object: the project's static libraries it links, and
# theirs in turn (found by walking LINK_LIBRARIES, so a library added later is covered),
# must be position-independent.
function(rad_make_pic target)
  if(NOT TARGET ${target})
    return()
  endif()
  get_target_property(aliased ${target} ALIASED_TARGET)
  if(aliased)
    set(target ${aliased})
  endif()
  get_target_property(imported ${target} IMPORTED)
  get_target_property(type ${target} TYPE)
  if(imported OR NOT type STREQUAL "STATIC_LIBRARY")
    return()
  endif()
  get_property(done GLOBAL PROPERTY RAD_PIC_DONE)
  if(target IN_LIST done)
    return()
  endif()
  set_property(GLOBAL APPEND PROPERTY RAD_PIC_DONE ${target})
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  get_target_property(deps ${target} LINK_LIBRARIES)
  if(deps)
    foreach(dep ${deps})
      rad_make_pic(${dep})
    endforeach()
  endif()
endfunction()
rad_make_pic(rad::render)

set(RAD_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/radiosity)

# NO_EXTRAS: no link-time optimisation or stripping (the libraries are not built for LTO).
pybind11_add_module(_radiosity MODULE NO_EXTRAS src/module.cpp)
target_link_libraries(_radiosity PRIVATE rad::render rad::io rad::solver rad::meshing rad::core rad_warnings)
set_target_properties(_radiosity PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${RAD_PYTHON_PACKAGE_DIR})

# The pure-Python part, copied beside the extension whenever it changes.
set(RAD_PYTHON_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/radiosity/__init__.py)
set(RAD_PYTHON_COPIES)
foreach(src ${RAD_PYTHON_SOURCES})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${RAD_PYTHON_PACKAGE_DIR}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${RAD_PYTHON_PACKAGE_DIR}/${name}
    DEPENDS ${src} COMMENT "Copying python/radiosity/${name}")
  list(APPEND RAD_PYTHON_COPIES ${RAD_PYTHON_PACKAGE_DIR}/${name})
endforeach()
add_custom_target(radiosity_python_package ALL DEPENDS ${RAD_PYTHON_COPIES})
add_dependencies(_radiosity radiosity_python_package rad_oiio)
