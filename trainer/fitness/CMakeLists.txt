# The batched model-based fitness engine (Monte Carlo rollouts) and its thread pool.
target_sources(fuzzyrl_trainer PRIVATE fitness.cpp thread_pool.cpp)
if(FUZZYRL_BUILD_BENCHMARKS AND EXISTS ${PROJECT_SOURCE_DIR}/trainer/bench/CMakeLists.txt)
  add_subdirectory(${PROJECT_SOURCE_DIR}/trainer/bench ${CMAKE_CURRENT_BINARY_DIR}/bench)
endif()
