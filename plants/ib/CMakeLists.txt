# Industrial Benchmark port: adds its sources to fuzzyrl_plants.
set(ib_sources
  ${CMAKE_CURRENT_SOURCE_DIR}/ib.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/ib_random.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/ib_golden.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/ib_plant.cpp)
target_sources(fuzzyrl_plants PRIVATE ${ib_sources})
# The golden trajectories are reproduced to the last bit; FMA contraction (with
# -march=native) would change roundings, so only this port's files turn it off.
set_source_files_properties(${ib_sources} TARGET_DIRECTORY fuzzyrl_plants
  PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")

if(FUZZYRL_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
