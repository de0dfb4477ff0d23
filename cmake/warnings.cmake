# Warnings for our own targets (not for fastddsgen's generated code).
function(fuzzyrl_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
    -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
endfunction()

# Native tuning is global so Eigen's kernels agree across translation units.
if(FUZZYRL_NATIVE)
  add_compile_options(-march=native)
endif()
