#pragma once
// Thin typed DDS endpoints for every process outside the controller (plant node,
// scenario runner, trainer, demo, CLI tools): the one place they set up DDS from.
//
// One DdsNode per process: the participant comes from fuzzyrl::make_participant()
// (localhost-only profile), with one publisher and one subscriber. Each endpoint takes
// its QoS from a named profile of config/dds/qos_profiles.xml (dds::qos::k*, dds_qos.hpp).
// Readers deliver
// every sample to a callback on Fast DDS's listener thread; writers and readers count
// their matches so callers can wait for discovery with a bound.
//
// Thread contract: create endpoints from one thread before data flows; write() may
// be called from any one thread; reader callbacks run on the DDS listener thread and
// must be quick and thread-safe with respect to their owner. Not real-time code.
#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <stdexcept>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "idl/dds_participant.hpp"
#include "idl/dds_qos.hpp"
#include "idl/fuzzyrlPubSubTypes.h"
#include "idl/tolerant_type.hpp"

namespace fuzzyrl::dds {

// The PubSubType that goes with a message type; Tolerant, so that a malformed sample
// from outside is dropped instead of throwing out of the reader (idl/tolerant_type.hpp).
template <typename T> struct PubSubOf;
template <> struct PubSubOf<msg::Observation> { using type = Tolerant<msg::ObservationPubSubType, msg::Observation>; };
template <> struct PubSubOf<msg::Action> { using type = Tolerant<msg::ActionPubSubType, msg::Action>; };
template <> struct PubSubOf<msg::Policy> { using type = Tolerant<msg::PolicyPubSubType, msg::Policy>; };
template <> struct PubSubOf<msg::ControllerStatus> {
  using type = Tolerant<msg::ControllerStatusPubSubType, msg::ControllerStatus>;
};
template <> struct PubSubOf<msg::PlantCommand> { using type = Tolerant<msg::PlantCommandPubSubType, msg::PlantCommand>; };

template <typename T>
class Writer : public eprosima::fastdds::dds::DataWriterListener {
 public:
  bool write(const T& sample) { return writer_->write(const_cast<T*>(&sample)); }
  int matched() const { return matched_.load(); }
  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& s) override {
    matched_.store(s.current_count);
  }
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;

 private:
  std::atomic<int> matched_{0};
};

template <typename T>
class Reader : public eprosima::fastdds::dds::DataReaderListener {
 public:
  explicit Reader(std::function<void(const T&)> on_sample) : on_sample_(std::move(on_sample)) {}
  int matched() const { return matched_.load(); }
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override {
    matched_.store(s.current_count);
  }
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    eprosima::fastdds::dds::SampleInfo info;
    // Take everything queued: a reader with keep-last depth > 1 may hold several.
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data && !dds::last_sample_malformed()) on_sample_(sample_);
    }
  }

 private:
  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
  std::function<void(const T&)> on_sample_;
  std::atomic<int> matched_{0};
  T sample_;
};

class DdsNode {
 public:
  DdsNode(int domain, const std::string& name, dds::Role role)
      : participant_(make_participant(domain, name, role)), role_(role) {
    publisher_ = participant_->create_publisher(eprosima::fastdds::dds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(eprosima::fastdds::dds::SUBSCRIBER_QOS_DEFAULT);
    if (publisher_ == nullptr || subscriber_ == nullptr) throw std::runtime_error("cannot create DDS publisher/subscriber");
  }
  DdsNode(const DdsNode&) = delete;
  DdsNode& operator=(const DdsNode&) = delete;
  // Entities go before their listeners (the participant is declared last).
  ~DdsNode() { participant_.reset(); }

  template <typename T>
  Writer<T>& make_writer(const std::string& topic_name, const std::string& qos_profile) {
    auto* topic = topic_for<T>(topic_name);
    auto w = std::make_unique<Writer<T>>();
    w->writer_ = publisher_->create_datawriter(topic, writer_qos(*publisher_, qos_profile), w.get());
    if (w->writer_ == nullptr) throw std::runtime_error("cannot create DDS writer on '" + topic_name + "'" + refusal_hint());
    auto& ref = *w;
    listeners_.push_back(std::move(w));
    return ref;
  }

  template <typename T>
  Reader<T>& make_reader(const std::string& topic_name, const std::string& qos_profile,
                         std::function<void(const T&)> cb) {
    auto* topic = topic_for<T>(topic_name);
    auto r = std::make_unique<Reader<T>>(std::move(cb));
    if (subscriber_->create_datareader(topic, reader_qos(*subscriber_, qos_profile), r.get()) == nullptr) {
      throw std::runtime_error("cannot create DDS reader on '" + topic_name + "'" + refusal_hint());
    }
    auto& ref = *r;
    listeners_.push_back(std::move(r));
    return ref;
  }

 private:
  // With DDS Security, the usual reason is the role's permissions.
  std::string refusal_hint() const {
    return dds::security_from_env() ? std::string(" (DDS Security is on: do the permissions of role '") +
                                          dds::role_name(role_) + "' allow it? tools/dds-security)"
                                    : std::string();
  }
  template <typename T>
  eprosima::fastdds::dds::Topic* topic_for(const std::string& name) {
    using PS = typename PubSubOf<T>::type;
    eprosima::fastdds::dds::TypeSupport type(new PS());
    // register_type is idempotent for one type name.
    type.register_type(participant_.get());
    if (auto it = topics_.find(name); it != topics_.end()) return it->second;
    auto* t = participant_->create_topic(name, type.get_type_name(), eprosima::fastdds::dds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw std::runtime_error("cannot create DDS topic '" + name + "'");
    topics_[name] = t;
    return t;
  }

  // Listener objects, type-erased; declared before the participant so that they are
  // destroyed after it.
  std::vector<std::shared_ptr<void>> listeners_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  dds::ParticipantPtr participant_;
  dds::Role role_;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
};

// Waits (bounded) until `ready()` is true; returns whether it became true.
template <typename Pred>
bool wait_for(Pred ready, std::chrono::duration<double> timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!ready()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

}  // namespace fuzzyrl::dds
