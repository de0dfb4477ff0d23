# Benchmarks of the fitness engine (Google Benchmark; not run by ctest) and the
# rank-correlation experiment (F~ against F over many policies).
add_executable(trainer_fitness_bench ${CMAKE_CURRENT_LIST_DIR}/fitness_bench.cpp)
fuzzyrl_warnings(trainer_fitness_bench)
target_link_libraries(trainer_fitness_bench PRIVATE fuzzyrl::trainer benchmark::benchmark)
add_executable(trainer_rank_experiment ${CMAKE_CURRENT_LIST_DIR}/rank_experiment.cpp)
fuzzyrl_warnings(trainer_rank_experiment)
target_link_libraries(trainer_rank_experiment PRIVATE fuzzyrl::trainer)
# IB world models side by side (window layouts and a small recurrent network).
add_executable(trainer_ib_model_experiment ${CMAKE_CURRENT_LIST_DIR}/ib_model_experiment.cpp)
fuzzyrl_warnings(trainer_ib_model_experiment)
target_link_libraries(trainer_ib_model_experiment PRIVATE fuzzyrl::trainer)
