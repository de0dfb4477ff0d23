# trainer/node: the trainer node (publishes policies over DDS, confirms them from the
# controller's status) and its exploration policy; part of fuzzyrl::trainer.
# PUBLIC fuzzyrl::controller: the policy <-> msg::Policy conversion (policy_msg.hpp);
# fuzzyrl::idl: the DDS types. Neither links the trainer back (no cycle). The node
# reuses the header-only typed endpoints of hil/dds_endpoints.hpp (no hil library).
target_sources(fuzzyrl_trainer PRIVATE exploration.cpp live_tracker.cpp policy_publisher.cpp trainer_node.cpp)
target_link_libraries(fuzzyrl_trainer PUBLIC fuzzyrl::controller fuzzyrl::idl)
