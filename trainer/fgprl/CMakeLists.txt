# trainer/fgprl: FGPRL, strongly typed GP of fuzzy policy trees, Pareto archive,
# final PSO tuning (part of fuzzyrl::trainer).
target_sources(fuzzyrl_trainer PRIVATE tree.cpp fgprl.cpp)
