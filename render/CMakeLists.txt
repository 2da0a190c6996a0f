# Headless pictures of a baked solution: primary rays traced with Embree through the
# display mesh (no X server, no GL). The VTK render and window stay in viewer/.
rad_module(render
  src/trace.cpp
  src/picture.cpp)
target_link_libraries(rad_render PUBLIC rad::io PRIVATE embree TBB::tbb)
