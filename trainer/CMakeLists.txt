# trainer/: world models, fitness engine, PSO, FPSRL, feature selection, FGPRL,
# trainer node (fuzzyrl::trainer). Grows with issues 4-6 and 9.
