# trainer/pso: the bounded-box particle swarm optimiser (part of fuzzyrl::trainer).
target_sources(fuzzyrl_trainer PRIVATE pso.cpp)
