# rad_warnings: the warning set every project target builds with.
add_library(rad_warnings INTERFACE)
target_compile_options(rad_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow=local
  -Wno-unused-parameter)

# rad_sanitize: address/undefined sanitizers when RAD_SANITIZE is set (see CMakePresets.json).
add_library(rad_sanitize INTERFACE)
if(RAD_SANITIZE)
  target_compile_options(rad_sanitize INTERFACE -fsanitize=${RAD_SANITIZE} -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(rad_sanitize INTERFACE -fsanitize=${RAD_SANITIZE})
endif()

# rad_module(NAME SOURCES... ) : a module library rad::NAME with public include/.
function(rad_module name)
  add_library(rad_${name} ${ARGN})
  add_library(rad::${name} ALIAS rad_${name})
  target_include_directories(rad_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(rad_${name} PRIVATE rad_warnings PUBLIC rad_sanitize)
endfunction()
