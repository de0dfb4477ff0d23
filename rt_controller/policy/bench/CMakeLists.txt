# bench_policy: Google Benchmark of single-state and batched evaluation, side by side
# with fuzzylite's C++ library running the same policies (imported from our FLL export).
# Not a test: run build/bin/bench_policy (see docs/notes/policy.md).
if(NOT TARGET PkgConfig::FUZZYLITE)
  message(STATUS "bench_policy: fuzzylite (libfuzzylite-dev) not found, benchmark not built")
  return()
endif()
add_executable(bench_policy bench_policy.cpp)
fuzzyrl_warnings(bench_policy)
target_link_libraries(bench_policy PRIVATE fuzzyrl::policy benchmark::benchmark PkgConfig::FUZZYLITE)
