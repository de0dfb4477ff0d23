# Controller tests (issue 7): lock-free pieces, the cycle, hot swap, bad input, the
# allocation proof, and integration with the real fuzzyrl-controller process.
add_executable(controller_unit_tests
  lockfree_test.cpp
  core_test.cpp
  intake_test.cpp
  shadow_test.cpp
  config_test.cpp)
fuzzyrl_warnings(controller_unit_tests)
target_link_libraries(controller_unit_tests PRIVATE fuzzyrl::controller GTest::gtest_main)
target_compile_definitions(controller_unit_tests PRIVATE FUZZYRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(controller_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# Own binary: it counts allocations (fuzzyrl::test_alloc_counter replaces the global
# operator new/delete).
add_executable(controller_alloc_test alloc_test.cpp)
fuzzyrl_warnings(controller_alloc_test)
target_link_libraries(controller_alloc_test PRIVATE fuzzyrl::controller fuzzyrl::test_alloc_counter GTest::gtest)
gtest_discover_tests(controller_alloc_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# Threads: hot swap every cycle, I/O paths; the one to run under the tsan preset.
add_executable(controller_stress_test stress_test.cpp)
fuzzyrl_warnings(controller_stress_test)
target_link_libraries(controller_stress_test PRIVATE fuzzyrl::controller GTest::gtest_main)
gtest_discover_tests(controller_stress_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT 120)

# The real process over real Fast DDS.
if(TARGET fuzzyrl-controller AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/process_test.cpp)
  add_executable(controller_process_test process_test.cpp)
  fuzzyrl_warnings(controller_process_test)
  target_link_libraries(controller_process_test PRIVATE fuzzyrl::controller fuzzyrl::test_support GTest::gtest_main)
  target_compile_definitions(controller_process_test PRIVATE
    FUZZYRL_CONTROLLER_EXE="$<TARGET_FILE:fuzzyrl-controller>"
    FUZZYRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(controller_process_test fuzzyrl-controller)
  gtest_discover_tests(controller_process_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 120)
endif()
