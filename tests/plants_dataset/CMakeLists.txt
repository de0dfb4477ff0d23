# Data set tests: determinism, layout, round trip (read_dataset and numpy), the
# plant's own transitions, bad files (table-driven), the `fuzzyrl dataset` command.
add_executable(plants_dataset_test dataset_test.cpp)
fuzzyrl_warnings(plants_dataset_test)
target_link_libraries(plants_dataset_test PRIVATE fuzzyrl::plants GTest::gtest_main)
gtest_discover_tests(plants_dataset_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# `fuzzyrl dataset`, run as a real process.
if(TARGET fuzzyrl)
  add_executable(plants_dataset_cli_test dataset_cli_test.cpp)
  fuzzyrl_warnings(plants_dataset_cli_test)
  target_link_libraries(plants_dataset_cli_test PRIVATE fuzzyrl::plants fuzzyrl::test_support nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(plants_dataset_cli_test PRIVATE FUZZYRL_CLI="$<TARGET_FILE:fuzzyrl>")
  add_dependencies(plants_dataset_cli_test fuzzyrl)
  gtest_discover_tests(plants_dataset_cli_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration)
endif()
