add_executable(idl_tests dds_participant_test.cpp dds_qos_test.cpp)
fuzzyrl_warnings(idl_tests)
target_link_libraries(idl_tests PRIVATE fuzzyrl::idl GTest::gtest_main)
gtest_discover_tests(idl_tests TEST_PREFIX "idl." DISCOVERY_TIMEOUT 30
  PROPERTIES LABELS unit ENVIRONMENT "FUZZYRL_DDS_PROFILE=" TIMEOUT 60)
