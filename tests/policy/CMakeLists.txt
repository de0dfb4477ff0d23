# Policy runtime tests: specs, complexity, validation, compiled evaluation (single and
# batch), JSON files, random policies, rendering, and the fuzzylite conformance test of
# the FLL/FCL export (runs the Debian `fuzzylite` program, a required test dependency).
find_program(FUZZYLITE_PROGRAM fuzzylite REQUIRED)
add_executable(policy_tests
  spec_test.cpp
  validate_test.cpp
  compiled_test.cpp
  json_test.cpp
  random_test.cpp
  render_test.cpp
  export_test.cpp
  uniform_random_test.cpp
  compiled_bytes_test.cpp)
fuzzyrl_warnings(policy_tests)
target_link_libraries(policy_tests PRIVATE fuzzyrl::policy fuzzyrl::test_alloc_counter GTest::gtest_main)
target_compile_definitions(policy_tests PRIVATE FUZZYLITE_PROGRAM="${FUZZYLITE_PROGRAM}")
gtest_discover_tests(policy_tests TEST_PREFIX "policy." DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# The command line as a real process (only where the CLI target exists in this build).
if(TARGET fuzzyrl)
  add_executable(policy_cli_tests cli_test.cpp)
  fuzzyrl_warnings(policy_cli_tests)
  target_link_libraries(policy_cli_tests PRIVATE fuzzyrl::test_support GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(policy_cli_tests PRIVATE FUZZYRL_CLI="$<TARGET_FILE:fuzzyrl>")
  add_dependencies(policy_cli_tests fuzzyrl)
  gtest_discover_tests(policy_cli_tests TEST_PREFIX "policy." DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration)
endif()
