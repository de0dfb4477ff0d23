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
  if(FUZZYRL_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
