# Unit tests of hil/: fault injector, scenario files, recording, reference rollout,
# recording analysis, the recording follower, the run's verdicts. No processes, no DDS traffic.
add_executable(hil_tests
  fault_injector_test.cpp
  scenario_test.cpp
  recording_test.cpp
  recording_follower_test.cpp
  verdict_test.cpp)
fuzzyrl_warnings(hil_tests)
target_link_libraries(hil_tests PRIVATE fuzzyrl::hil GTest::gtest_main)
target_compile_definitions(hil_tests PRIVATE
  FUZZYRL_HIL_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/hil/scenarios")
gtest_discover_tests(hil_tests TEST_PREFIX "" DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
