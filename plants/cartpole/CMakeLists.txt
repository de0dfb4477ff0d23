# Cart-pole on Bullet: adds its sources to fuzzyrl_plants. Bullet's double-precision
# build (PkgConfig::BULLET, found at the top level) is what gives the accuracy.
target_sources(fuzzyrl_plants PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cartpole_plant.cpp)
target_link_libraries(fuzzyrl_plants PRIVATE PkgConfig::BULLET)
# BT_USE_DOUBLE_PRECISION must match the library everywhere Bullet headers are seen;
# only cartpole_plant.cpp includes them, so the definition stays private.

if(FUZZYRL_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
