# Unit tests of the fitness engine (trainer/fitness).
if(TARGET fuzzyrl::trainer)
  add_executable(trainer_fitness_tests fitness_test.cpp)
  fuzzyrl_warnings(trainer_fitness_tests)
  target_link_libraries(trainer_fitness_tests PRIVATE fuzzyrl::trainer GTest::gtest_main)
  target_compile_definitions(trainer_fitness_tests PRIVATE FUZZYRL_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  gtest_discover_tests(trainer_fitness_tests TEST_PREFIX "trainer_fitness." DISCOVERY_TIMEOUT 60)
endif()
