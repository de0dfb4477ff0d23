# plants/: plant dynamics as plain C++ (no DDS): cart-pole on Bullet and the
# Industrial Benchmark port, behind plant.hpp; plus the paper's data sets.
# One target, fuzzyrl::plants; each subfolder adds its sources to it.
add_library(fuzzyrl_plants STATIC registry.cpp)
add_library(fuzzyrl::plants ALIAS fuzzyrl_plants)
fuzzyrl_warnings(fuzzyrl_plants)
target_include_directories(fuzzyrl_plants PUBLIC ${PROJECT_SOURCE_DIR})
add_subdirectory(ib)
add_subdirectory(cartpole)
add_subdirectory(mountaincar)
add_subdirectory(dataset)
