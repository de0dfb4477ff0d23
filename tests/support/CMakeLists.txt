# The tests' shared helpers (not a test folder; tests/CMakeLists.txt adds it first):
#   fuzzyrl::test_support       child processes, bounded waits, temporary folders;
#   fuzzyrl::test_alloc_counter the allocation counter (alloc_guard.hpp). An object
#     library, not part of the static one: it replaces the global operator new/delete
#     (and malloc outside the sanitizer builds), which must be linked into a test
#     executable exactly once and only into the executables that count.
add_library(fuzzyrl_test_support STATIC process.cpp temp_dir.cpp)
add_library(fuzzyrl::test_support ALIAS fuzzyrl_test_support)
fuzzyrl_warnings(fuzzyrl_test_support)
target_include_directories(fuzzyrl_test_support PUBLIC ${PROJECT_SOURCE_DIR})

add_library(fuzzyrl_test_alloc_counter OBJECT alloc_guard.cpp)
add_library(fuzzyrl::test_alloc_counter ALIAS fuzzyrl_test_alloc_counter)
fuzzyrl_warnings(fuzzyrl_test_alloc_counter)
target_include_directories(fuzzyrl_test_alloc_counter PUBLIC ${PROJECT_SOURCE_DIR})
# ASan and TSan define malloc themselves: there, only operator new/delete are counted.
if(FUZZYRL_SANITIZE)
  target_compile_definitions(fuzzyrl_test_alloc_counter PRIVATE FUZZYRL_TEST_COUNT_MALLOC=0)
else()
  target_compile_definitions(fuzzyrl_test_alloc_counter PRIVATE FUZZYRL_TEST_COUNT_MALLOC=1)
endif()
