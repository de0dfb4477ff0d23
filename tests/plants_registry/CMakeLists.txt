# The plant registry (plants/registry.hpp): every entry is whole, and every layer's
# own per-plant part (policy spec, wire id, data set protocol) knows every plant.
add_executable(plants_registry_test registry_test.cpp)
fuzzyrl_warnings(plants_registry_test)
target_link_libraries(plants_registry_test PRIVATE fuzzyrl::plants fuzzyrl::policy fuzzyrl::idl GTest::gtest_main)
gtest_discover_tests(plants_registry_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
