# World models: feed-forward networks on Eigen, cart-pole and IB models, model files.
target_sources(fuzzyrl_trainer PRIVATE cartpole_equations.cpp mlp.cpp tile_mlp.cpp world_model.cpp ib_model.cpp)
