# Tests of the searches' scale-out (trainer/distributed): the engine in one process,
# and real mpirun jobs of the fuzzyrl command (where MPI was found).
if(TARGET fuzzyrl::trainer)
  add_executable(trainer_distributed_tests distributed_test.cpp)
  fuzzyrl_warnings(trainer_distributed_tests)
  target_link_libraries(trainer_distributed_tests PRIVATE fuzzyrl::trainer GTest::gtest_main)
  gtest_discover_tests(trainer_distributed_tests TEST_PREFIX "trainer_distributed." DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endif()
if(TARGET fuzzyrl AND MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  add_executable(trainer_distributed_mpi_tests mpi_cli_test.cpp)
  fuzzyrl_warnings(trainer_distributed_mpi_tests)
  add_dependencies(trainer_distributed_mpi_tests fuzzyrl)
  target_compile_definitions(trainer_distributed_mpi_tests PRIVATE FUZZYRL_CLI="$<TARGET_FILE:fuzzyrl>"
    FUZZYRL_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  target_link_libraries(trainer_distributed_mpi_tests PRIVATE fuzzyrl::test_support nlohmann_json::nlohmann_json GTest::gtest_main)
  # One at a time: each test starts jobs of up to 3 ranks on this machine's cores.
  gtest_discover_tests(trainer_distributed_mpi_tests TEST_PREFIX "trainer_distributed." DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300)
endif()
