# tools/: the `fuzzyrl` command line (build/bin/fuzzyrl) and scripts (setup, test,
# demo, plots). Each subcommand is one cli/cmd_*.cpp that registers itself
# (cli/command.hpp), so the sources are collected rather than listed.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(fuzzyrl ${cli_sources})
string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type_upper)
# `fuzzyrl version`: the commit, checked at every build (the header changes only with it).
set(build_info ${CMAKE_CURRENT_BINARY_DIR}/generated/fuzzyrl_build_info.hpp)
add_custom_target(fuzzyrl_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${build_info} -P ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${build_info}
  COMMENT "fuzzyrl version: the source commit")
add_dependencies(fuzzyrl fuzzyrl_build_info)
target_include_directories(fuzzyrl PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
fuzzyrl_warnings(fuzzyrl)
target_include_directories(fuzzyrl PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(fuzzyrl PRIVATE
  FUZZYRL_VERSION="${PROJECT_VERSION}"
  FUZZYRL_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  FUZZYRL_CXX_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  FUZZYRL_CXX_FLAGS="${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${build_type_upper}}"
  FUZZYRL_NATIVE_BUILD=$<BOOL:${FUZZYRL_NATIVE}>
  FUZZYRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(fuzzyrl PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
# The CLI ties every area together: link each area library that exists.
foreach(lib fuzzyrl::policy fuzzyrl::plants fuzzyrl::trainer fuzzyrl::hil fuzzyrl::controller fuzzyrl::idl)
  if(TARGET ${lib})
    target_link_libraries(fuzzyrl PRIVATE ${lib})
  endif()
endforeach()
