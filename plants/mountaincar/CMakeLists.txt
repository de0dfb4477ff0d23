# The continuous mountain car: adds its source to fuzzyrl_plants.
target_sources(fuzzyrl_plants PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/mountaincar_plant.cpp)
