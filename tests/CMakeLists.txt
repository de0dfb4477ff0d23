# tests/: one folder per area (unit tests) plus integration/ (real processes over
# real Fast DDS). Each folder with a CMakeLists.txt is picked up.
include(GoogleTest)
file(GLOB children LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(child ${children})
  if(IS_DIRECTORY ${child} AND EXISTS ${child}/CMakeLists.txt)
    add_subdirectory(${child})
  endif()
endforeach()
