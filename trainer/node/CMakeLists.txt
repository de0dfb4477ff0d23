# trainer/node: the trainer node (publishes policies over DDS, confirms them from the
# controller's status) and its exploration policy; part of fuzzyrl::trainer.
# PUBLIC fuzzyrl::idl, the DDS layer: types, typed endpoints, the policy <-> msg::Policy
# conversion and the shadow gate. The trainer needs neither the controller nor the
# harness.
target_sources(fuzzyrl_trainer PRIVATE deployment.cpp exploration.cpp fgprl_rounds.cpp fpsrl_rounds.cpp live_link.cpp live_tracker.cpp policy_publisher.cpp recording.cpp run_files.cpp search_model.cpp
                                       trainer_node.cpp)
target_link_libraries(fuzzyrl_trainer PUBLIC fuzzyrl::idl)
