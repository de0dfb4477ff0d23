# tests/: one folder per area (unit tests) plus integration/ (real processes over
# real Fast DDS). Each folder with a CMakeLists.txt is picked up; support/ (the helpers
# the tests share, fuzzyrl::test_support) first.
include(GoogleTest)
add_subdirectory(support)
file(GLOB children LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(child ${children})
  if(IS_DIRECTORY ${child} AND EXISTS ${child}/CMakeLists.txt AND NOT child STREQUAL "${CMAKE_CURRENT_SOURCE_DIR}/support")
    add_subdirectory(${child})
  endif()
endforeach()

# The layer rules of the include graph (CONTRIBUTING.md, "Layers"): a script over the
# sources, so it runs in every build, the sanitizer ones included.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Layers.IncludeGraphFollowsTheRules
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check-layers ${PROJECT_SOURCE_DIR})
set_tests_properties(Layers.IncludeGraphFollowsTheRules PROPERTIES LABELS unit)
