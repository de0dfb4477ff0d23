# Tests of the Industrial Benchmark port (plants/ib). The golden trajectories (golden/,
# from the reference implementation) are in the repository, so that any clone passes.
set(IB_GOLDEN_DIR "${CMAKE_CURRENT_SOURCE_DIR}/golden")

add_executable(plants_ib_tests
  ib_random_test.cpp
  ib_model_test.cpp
  ib_golden_test.cpp
  ib_plant_test.cpp
  ib_stats_test.cpp)
fuzzyrl_warnings(plants_ib_tests)
target_compile_definitions(plants_ib_tests PRIVATE FUZZYRL_IB_GOLDEN_DIR="${IB_GOLDEN_DIR}")
# The tests compare the port's doubles with ==; contraction into FMA (-march=native)
# would make the test's own arithmetic differ from the port's by an ulp.
target_compile_options(plants_ib_tests PRIVATE -ffp-contract=off)
# fuzzyrl::test_alloc_counter: ib_plant_test counts allocations per step.
target_link_libraries(plants_ib_tests PRIVATE fuzzyrl::plants fuzzyrl::test_alloc_counter GTest::gtest GTest::gtest_main)
gtest_discover_tests(plants_ib_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# The `fuzzyrl ib-replay` command, run as a real process.
if(TARGET fuzzyrl)
  add_executable(plants_ib_cli_tests ib_cli_test.cpp)
  fuzzyrl_warnings(plants_ib_cli_tests)
  add_dependencies(plants_ib_cli_tests fuzzyrl)
  target_compile_definitions(plants_ib_cli_tests PRIVATE
    FUZZYRL_IB_GOLDEN_DIR="${IB_GOLDEN_DIR}"
    FUZZYRL_CLI="$<TARGET_FILE:fuzzyrl>")
  target_link_libraries(plants_ib_cli_tests PRIVATE fuzzyrl::test_support nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  gtest_discover_tests(plants_ib_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration)
endif()
