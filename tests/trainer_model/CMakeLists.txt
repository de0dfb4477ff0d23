# Unit tests of the world models (trainer/model): networks, training, model files, data checks.
if(TARGET fuzzyrl::trainer)
  add_executable(trainer_model_tests mlp_test.cpp world_model_test.cpp)
  fuzzyrl_warnings(trainer_model_tests)
  target_link_libraries(trainer_model_tests PRIVATE fuzzyrl::trainer GTest::gtest_main)
  gtest_discover_tests(trainer_model_tests TEST_PREFIX "trainer_model." DISCOVERY_TIMEOUT 60)
endif()
