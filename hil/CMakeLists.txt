# hil/: plant nodes, scenario runner, fault injection, recording (fuzzyrl::hil).
# Depends on plants (the dynamics), idl (the DDS layer) and the policy runtime (policies,
# the observation window of the in-process reference rollout, the timing histograms);
# not on the controller, which it talks to over DDS only.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HIL_TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)

add_library(fuzzyrl_hil STATIC
  controller_status.cpp
  episodes.cpp
  fault_injector.cpp
  plant_node.cpp
  process.cpp
  recorder.cpp
  recording_follower.cpp
  rollout.cpp
  runner.cpp
  scenario.cpp
  verdict.cpp)
add_library(fuzzyrl::hil ALIAS fuzzyrl_hil)
fuzzyrl_warnings(fuzzyrl_hil)
target_include_directories(fuzzyrl_hil PUBLIC ${PROJECT_SOURCE_DIR})
# PUBLIC: the headers use the generated DDS types, policies and nlohmann::json summaries.
target_link_libraries(fuzzyrl_hil
  PUBLIC fuzzyrl::plants fuzzyrl::idl fuzzyrl::policy nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PkgConfig::HIL_TOMLPP)
# The plot script lives in the source tree (tools/plots/hil_plots.py).
target_compile_definitions(fuzzyrl_hil PRIVATE FUZZYRL_HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
