# FUZZYRL_SANITIZE=address,undefined (preset asan) or thread (preset tsan). Debug
# information comes from the build type (the presets: -O1 with line tables only).
if(FUZZYRL_SANITIZE)
  add_compile_options(-fsanitize=${FUZZYRL_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${FUZZYRL_SANITIZE})
  if(FUZZYRL_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
endif()

# FUZZYRL_FUZZ (clang only; preset asan): every library also gets libFuzzer's coverage
# instrumentation, so that the fuzz targets of tests/fuzz (which add -fsanitize=fuzzer
# themselves) see coverage inside them; one build serves the unit tests and the fuzzers.
if(FUZZYRL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FUZZYRL_FUZZ needs clang (libFuzzer), got ${CMAKE_CXX_COMPILER_ID}: use the asan preset")
  endif()
  if(NOT FUZZYRL_SANITIZE MATCHES "address")
    message(FATAL_ERROR "FUZZYRL_FUZZ needs FUZZYRL_SANITIZE=address,undefined (the asan preset)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
  # Without -march=native the 16-float vectors of trainer/model/simd.hpp span several
  # registers; clang warns at every function taking one (only these inline helpers do).
  add_compile_options(-Wno-psabi)
endif()
