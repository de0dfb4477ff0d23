# fuzzyrl::policy: fuzzy policy description, validation, compiled evaluation, files,
# random policies, human rendering and FLL/FCL export. Depends on nothing of ours.
add_library(fuzzyrl_policy STATIC
  policy.cpp
  validate.cpp
  compiled_policy.cpp
  policy_json.cpp
  random_policy.cpp
  render.cpp
  export.cpp)
add_library(fuzzyrl::policy ALIAS fuzzyrl_policy)
fuzzyrl_warnings(fuzzyrl_policy)
target_include_directories(fuzzyrl_policy PUBLIC ${PROJECT_SOURCE_DIR})
# PRIVATE: JSON is an implementation detail of files and validation (the API passes
# provenance as a string).
target_link_libraries(fuzzyrl_policy PRIVATE nlohmann_json::nlohmann_json)

if(FUZZYRL_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
