# The bottom layer: vectors and colours, errors with file:line, atomic files, CSV, number
# formatting -- one of each, no third-party dependency.
rad_module(core
  src/atomic_file.cpp)
