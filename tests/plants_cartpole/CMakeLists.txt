# Cart-pole plant tests: dynamics against the analytic model, conservation, signs,
# reward, bad input, resets (plants_cartpole_test); no allocation per step and
# thread independence (plants_cartpole_realtime_test, its own binary because it
# counts allocations: fuzzyrl::test_alloc_counter replaces the global operator new).
add_executable(plants_cartpole_test cartpole_dynamics_test.cpp)
fuzzyrl_warnings(plants_cartpole_test)
target_link_libraries(plants_cartpole_test PRIVATE fuzzyrl::plants GTest::gtest_main)
gtest_discover_tests(plants_cartpole_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

add_executable(plants_cartpole_realtime_test cartpole_realtime_test.cpp)
fuzzyrl_warnings(plants_cartpole_realtime_test)
target_link_libraries(plants_cartpole_realtime_test PRIVATE fuzzyrl::plants PkgConfig::BULLET
                      fuzzyrl::test_alloc_counter GTest::gtest_main Threads::Threads)
gtest_discover_tests(plants_cartpole_realtime_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# `fuzzyrl plant trace`, run as a real process.
if(TARGET fuzzyrl)
  add_executable(plants_cartpole_cli_test cartpole_cli_test.cpp)
  fuzzyrl_warnings(plants_cartpole_cli_test)
  target_link_libraries(plants_cartpole_cli_test PRIVATE fuzzyrl::plants fuzzyrl::test_support GTest::gtest_main)
  target_compile_definitions(plants_cartpole_cli_test PRIVATE FUZZYRL_CLI="$<TARGET_FILE:fuzzyrl>")
  add_dependencies(plants_cartpole_cli_test fuzzyrl)
  gtest_discover_tests(plants_cartpole_cli_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration)
endif()
