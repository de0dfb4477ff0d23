# The trainer node and the main demo (issue 9): the exploration policy in closed loop
# on the plant library, the trainer CLI offline on a data set, and `fuzzyrl demo --quick`
# with real processes over real Fast DDS (its own domain id).
if(TARGET fuzzyrl AND TARGET fuzzyrl-controller AND TARGET fuzzyrl::trainer)
  add_executable(integration_demo_test exploration_test.cpp live_tracker_test.cpp demo_test.cpp
                 runs_cli_test.cpp)
  fuzzyrl_warnings(integration_demo_test)
  target_link_libraries(integration_demo_test PRIVATE fuzzyrl::trainer fuzzyrl::plants fuzzyrl::test_support
                        nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(integration_demo_test PRIVATE FUZZYRL_CLI="$<TARGET_FILE:fuzzyrl>")
  add_dependencies(integration_demo_test fuzzyrl fuzzyrl-controller)
  gtest_discover_tests(integration_demo_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS slow TIMEOUT 400)
endif()

# The trainer node offline (no DDS) with FGPRL on tiny data sets (cart-pole and IB).
if(TARGET fuzzyrl::trainer)
  add_executable(trainer_node_test trainer_node_test.cpp)
  fuzzyrl_warnings(trainer_node_test)
  target_link_libraries(trainer_node_test PRIVATE fuzzyrl::trainer fuzzyrl::plants nlohmann_json::nlohmann_json
                        GTest::gtest_main)
  gtest_discover_tests(trainer_node_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 120)
endif()
