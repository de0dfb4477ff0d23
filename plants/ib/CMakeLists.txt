# Industrial Benchmark port: adds its sources to fuzzyrl_plants.
