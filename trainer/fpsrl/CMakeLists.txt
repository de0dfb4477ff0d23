# trainer/fpsrl: FPSRL's parameter encoding and driver, PSO-P labelling and AMIFS
# feature selection (part of fuzzyrl::trainer).
target_sources(fuzzyrl_trainer PRIVATE encoding.cpp amifs.cpp psop.cpp fpsrl.cpp)
