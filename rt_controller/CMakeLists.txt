# rt_controller/: the fuzzy policy runtime (fuzzyrl::policy, linked by the trainer
# too) and the real-time controller node (fuzzyrl-controller).
