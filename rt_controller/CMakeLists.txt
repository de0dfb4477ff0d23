# rt_controller/: the fuzzy policy runtime (policy/, target fuzzyrl::policy, linked by
# the trainer too) and the real-time controller node (controller/, fuzzyrl-controller).
add_subdirectory(policy)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/controller/CMakeLists.txt)
  add_subdirectory(controller)
endif()
