# The continuous mountain car: its dynamics against Gym's update rule written out
# again, the walls, the goal reward, bad input, no allocation per step
# (plants_mountaincar_test); and the whole path as a user runs it, as real processes:
# dataset, model train, fpsrl, evaluate --real, hil run with the scenario over real
# Fast DDS (plants_mountaincar_cli_test, domain 213).
add_executable(plants_mountaincar_test mountaincar_test.cpp)
fuzzyrl_warnings(plants_mountaincar_test)
target_link_libraries(plants_mountaincar_test PRIVATE fuzzyrl::plants fuzzyrl::test_alloc_counter GTest::gtest_main)
gtest_discover_tests(plants_mountaincar_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

if(TARGET fuzzyrl AND TARGET fuzzyrl-controller)
  add_executable(plants_mountaincar_cli_test mountaincar_cli_test.cpp)
  fuzzyrl_warnings(plants_mountaincar_cli_test)
  target_link_libraries(plants_mountaincar_cli_test PRIVATE fuzzyrl::test_support nlohmann_json::nlohmann_json
                        GTest::gtest_main)
  target_compile_definitions(plants_mountaincar_cli_test PRIVATE FUZZYRL_CLI="$<TARGET_FILE:fuzzyrl>"
                             FUZZYRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(plants_mountaincar_cli_test fuzzyrl fuzzyrl-controller)
  gtest_discover_tests(plants_mountaincar_cli_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 300)
endif()
