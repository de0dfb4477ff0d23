# IB steps per second on one core (Google Benchmark; not run by ctest).
add_executable(ib_bench ib_bench.cpp)
fuzzyrl_warnings(ib_bench)
target_link_libraries(ib_bench PRIVATE fuzzyrl::plants benchmark::benchmark)
