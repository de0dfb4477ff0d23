#include "idl/dds_qos.hpp"

#include <cstdlib>
#include <stdexcept>

#include "idl/dds_participant.hpp"

namespace fuzzyrl::dds {

using eprosima::fastrtps::types::ReturnCode_t;

std::string qos_profile_path() {
  if (const char* env = std::getenv("FUZZYRL_DDS_QOS"); env != nullptr && *env != '\0') return env;
  return FUZZYRL_DEFAULT_DDS_QOS;
}

void load_qos_profiles() { load_profile_file(qos_profile_path(), "set FUZZYRL_DDS_QOS to a valid file"); }

eprosima::fastdds::dds::DataWriterQos writer_qos(const eprosima::fastdds::dds::Publisher& publisher,
                                                 const std::string& profile) {
  load_qos_profiles();
  eprosima::fastdds::dds::DataWriterQos qos;
  if (publisher.get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("QoS file '" + qos_profile_path() + "' has no data_writer profile '" + profile + "'");
  }
  return qos;
}

eprosima::fastdds::dds::DataReaderQos reader_qos(const eprosima::fastdds::dds::Subscriber& subscriber,
                                                 const std::string& profile) {
  load_qos_profiles();
  eprosima::fastdds::dds::DataReaderQos qos;
  if (subscriber.get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("QoS file '" + qos_profile_path() + "' has no data_reader profile '" + profile + "'");
  }
  return qos;
}

}  // namespace fuzzyrl::dds
