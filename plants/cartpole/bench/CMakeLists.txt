# Cart-pole steps per second on one core (Google Benchmark; not run by ctest).
add_executable(cartpole_bench cartpole_bench.cpp)
fuzzyrl_warnings(cartpole_bench)
target_link_libraries(cartpole_bench PRIVATE fuzzyrl::plants benchmark::benchmark)

# Accuracy against the analytic model for 10/20/40 substeps (prints JSON).
add_executable(cartpole_accuracy cartpole_accuracy.cpp)
fuzzyrl_warnings(cartpole_accuracy)
target_link_libraries(cartpole_accuracy PRIVATE fuzzyrl::plants)
