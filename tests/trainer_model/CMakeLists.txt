# Unit tests of the world models (trainer/model): networks, training, model files, data checks.
if(TARGET fuzzyrl::trainer)
  add_executable(trainer_model_tests mlp_test.cpp world_model_test.cpp ib_model_test.cpp simd_test.cpp seeds_test.cpp
                                     cartpole_equations_test.cpp)
  fuzzyrl_warnings(trainer_model_tests)
  # A swing-up policy the equations model and the Bullet plant score alike.
  target_compile_definitions(trainer_model_tests PRIVATE
                             FUZZYRL_SWINGUP_POLICY="${PROJECT_SOURCE_DIR}/hil/scenarios/policies/cartpole_swingup.json")
  target_link_libraries(trainer_model_tests PRIVATE fuzzyrl::trainer GTest::gtest_main)
  gtest_discover_tests(trainer_model_tests TEST_PREFIX "trainer_model." DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
  # `fuzzyrl model train|eval`, `evaluate`, `compare` and `paper` as real processes.
  if(TARGET fuzzyrl)
    add_executable(trainer_model_cli_tests ib_model_cli_test.cpp compare_cli_test.cpp paper_cli_test.cpp
                                           model_cli_test.cpp)
    fuzzyrl_warnings(trainer_model_cli_tests)
    target_compile_definitions(trainer_model_cli_tests PRIVATE
                               FUZZYRL_SWINGUP_POLICY="${PROJECT_SOURCE_DIR}/hil/scenarios/policies/cartpole_swingup.json")
    add_dependencies(trainer_model_cli_tests fuzzyrl)
    target_compile_definitions(trainer_model_cli_tests PRIVATE FUZZYRL_CLI="$<TARGET_FILE:fuzzyrl>")
    target_link_libraries(trainer_model_cli_tests PRIVATE fuzzyrl::test_support nlohmann_json::nlohmann_json GTest::gtest_main)
    target_include_directories(trainer_model_cli_tests PRIVATE ${PROJECT_SOURCE_DIR})
    gtest_discover_tests(trainer_model_cli_tests TEST_PREFIX "trainer_model." DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration)
  endif()
endif()
