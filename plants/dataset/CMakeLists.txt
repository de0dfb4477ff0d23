# The paper's data sets: adds its sources to fuzzyrl_plants (generation runs worker
# threads).
target_sources(fuzzyrl_plants PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/dataset.cpp)
target_link_libraries(fuzzyrl_plants PUBLIC Threads::Threads)

if(FUZZYRL_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
