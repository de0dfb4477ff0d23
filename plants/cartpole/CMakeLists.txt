# Cart-pole on Bullet: adds its sources to fuzzyrl_plants.
