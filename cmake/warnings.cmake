# Warnings for our own targets (not for fastddsgen's generated code). FUZZYRL_WERROR
# (preset dev, and so tools/setup's build/ and CI) makes them errors.
option(FUZZYRL_WERROR "Treat the warnings of fuzzyrl_warnings() as errors (on in preset dev)" OFF)
function(fuzzyrl_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
    -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough
    # -Wpsabi only notes that 64-byte vectors (trainer/model/simd.hpp) pass differently
    # than with GCC < 4.6 when the CPU lacks AVX-512; they pass only between the inline
    # helpers of one build, and the note would make -Werror depend on the build machine.
    -Wno-psabi)
  # GCC 12 flags its own AVX-512 headers (`__m512 __Y = __Y;` in _mm512_undefined_ps,
  # inlined into Eigen's packet transposes) as "may be used uninitialized" in every
  # file that multiplies Eigen matrices with -march=native (GCC bug 105593, fixed in
  # 13). Under -Werror that false report cost the build its -march=native once; here it
  # is silenced for GCC 12 only.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
  if(FUZZYRL_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
