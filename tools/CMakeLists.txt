# tools/: the `fuzzyrl` command line (build/bin/fuzzyrl) and scripts (setup, test,
# demo, plots). Each subcommand is one cli/cmd_*.cpp that registers itself
# (cli/command.hpp), so the sources are collected rather than listed.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(fuzzyrl ${cli_sources})
fuzzyrl_warnings(fuzzyrl)
target_include_directories(fuzzyrl PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(fuzzyrl PRIVATE
  FUZZYRL_VERSION="${PROJECT_VERSION}"
  FUZZYRL_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  FUZZYRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(fuzzyrl PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
# The CLI ties every area together: link each area library that exists.
foreach(lib fuzzyrl::policy fuzzyrl::plants fuzzyrl::trainer fuzzyrl::hil fuzzyrl::controller fuzzyrl::idl)
  if(TARGET ${lib})
    target_link_libraries(fuzzyrl PRIVATE ${lib})
  endif()
endforeach()
