#pragma once
// QoS of the controller's topics, in one place so that every publisher and
// subscriber of the project can match them (DESIGN.md "DDS contract").
//  - observation reader: best effort, keep last 1 (matches best-effort and reliable
//    plant writers);
//  - action writer: reliable (matches reliable lockstep readers and best-effort
//    real-time readers) or best effort when configured, keep last 8;
//  - policy: reliable, transient local, keep last 1 (a restarted controller gets the latest);
//  - status: reliable, keep last 4.
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace fuzzyrl::controller {

inline eprosima::fastdds::dds::DataReaderQos observation_reader_qos() {
  using namespace eprosima::fastdds::dds;
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  q.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  return q;
}

inline eprosima::fastdds::dds::DataWriterQos action_writer_qos(bool reliable) {
  using namespace eprosima::fastdds::dds;
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = reliable ? RELIABLE_RELIABILITY_QOS : BEST_EFFORT_RELIABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = 8;
  return q;
}

inline eprosima::fastdds::dds::DataReaderQos policy_reader_qos() {
  using namespace eprosima::fastdds::dds;
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  // More than one: a deployer's active and shadow writers both offer their newest
  // sample to a (re)joining controller at once, and neither may replace the other
  // before the listener takes it.
  q.history().depth = 4;
  return q;
}

inline eprosima::fastdds::dds::DataWriterQos policy_writer_qos() {
  using namespace eprosima::fastdds::dds;
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  return q;
}

inline eprosima::fastdds::dds::DataWriterQos status_writer_qos() {
  using namespace eprosima::fastdds::dds;
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = 4;
  return q;
}

inline eprosima::fastdds::dds::DataReaderQos status_reader_qos() {
  using namespace eprosima::fastdds::dds;
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = 4;
  return q;
}

}  // namespace fuzzyrl::controller
