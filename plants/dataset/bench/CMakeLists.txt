# Paper data set generation time (Google Benchmark; not run by ctest).
add_executable(dataset_bench dataset_bench.cpp)
fuzzyrl_warnings(dataset_bench)
target_link_libraries(dataset_bench PRIVATE fuzzyrl::plants benchmark::benchmark)
