#pragma once
// Readers of samples from outside the process: a generated PubSubType whose deserialize()
// never throws.
//
// fastddsgen's deserialize() catches only Fast CDR's NotEnoughMemoryException; a sample
// with a bad encapsulation header throws BadParamException out of take_next_sample() and
// ends the process (8 bytes on the policy topic stopped the controller; tests/fuzz,
// fuzz_policy_msg). Tolerant<PubSub, Sample> turns every Fast CDR exception (and a
// truncated sample) into a default sample and returns false, which makes Fast DDS 2.9.1
// drop the sample; `on_malformed`, if given, hears of it (the controller counts it as a
// rejected policy). It also marks the sample on the calling thread, for a reader that
// gets it all the same: last_sample_malformed() after each take.
//
// Thread contract: deserialize() runs on the thread that takes the sample, and so does
// `on_malformed`; the flag is thread-local, so each reader thread sees its own last take.
#include <functional>
#include <string>
#include <utility>

#include <fastcdr/exceptions/Exception.h>
#include <fastdds/rtps/common/SerializedPayload.h>

namespace fuzzyrl::dds {

namespace detail {
inline bool& malformed_flag() {
  thread_local bool malformed = false;
  return malformed;
}
}  // namespace detail

// Whether the last sample this thread decoded through a Tolerant type was malformed.
inline bool last_sample_malformed() { return detail::malformed_flag(); }

template <typename PubSub, typename Sample>
class Tolerant : public PubSub {
 public:
  explicit Tolerant(std::function<void(const std::string& why)> on_malformed = {})
      : on_malformed_(std::move(on_malformed)) {}

  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    detail::malformed_flag() = false;
    std::string why = "truncated";
    try {
      if (PubSub::deserialize(payload, data)) return true;
    } catch (const eprosima::fastcdr::exception::Exception& e) {
      why = e.what();
    }
    // Nothing of it is kept.
    *static_cast<Sample*>(data) = Sample{};
    detail::malformed_flag() = true;
    if (on_malformed_) on_malformed_(why);
    return false;
  }

 private:
  std::function<void(const std::string&)> on_malformed_;
};

}  // namespace fuzzyrl::dds
