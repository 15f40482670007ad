#pragma once
/// What a DDS participant learns by discovery about the others: their names, lease durations and
/// locators, and their writers' topics, types and partitions, as a DDS tool (or ROS 2) sees them.
/// For tests/dds/test_profiles.cpp and the aquapath-probe tool of the system tests.

#include <fastrtps/utils/IPLocator.h>

#include <chrono>
#include <condition_variable>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <functional>
#include <mutex>
#include <set>
#include <sstream>
#include <string>

namespace aquapath::dds {

class DiscoveryProbe : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  struct Seen {
    std::set<std::string> participants;  // "NAME lease_s=L locators=A,B"
    std::set<std::string> writers;       // "TOPIC TYPE partitions=P,Q"
    std::set<std::string> gone;          // names of participants that left
  };

  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    const std::string name = info.info.m_participantName.to_string();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (info.status == Status::DISCOVERED_PARTICIPANT) {
        std::ostringstream line;
        const auto& lease = info.info.m_leaseDuration;
        line << name << " lease_s=" << (lease.seconds + lease.nanosec * 1e-9) << " locators=";
        std::set<std::string> addresses;
        for (const auto& l : info.info.metatraffic_locators.unicast) {
          addresses.insert(eprosima::fastrtps::rtps::IPLocator::ip_to_string(l));
        }
        for (const auto& l : info.info.default_locators.unicast) {
          addresses.insert(eprosima::fastrtps::rtps::IPLocator::ip_to_string(l));
        }
        std::string sep;
        for (const auto& a : addresses) line << sep << a, sep = ",";
        seen_.participants.insert(line.str());
      } else {
        seen_.gone.insert(name);
      }
    }
    cv_.notify_all();
  }

  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    std::ostringstream line;
    line << info.info.topicName().to_string() << " " << info.info.typeName().to_string() << " partitions=";
    std::string sep;
    for (const auto& p : info.info.m_qos.m_partition.names()) line << sep << p, sep = ",";
    {
      std::lock_guard<std::mutex> lock(mutex_);
      seen_.writers.insert(line.str());
    }
    cv_.notify_all();
  }

  Seen seen() {
    std::lock_guard<std::mutex> lock(mutex_);
    return seen_;
  }
  /// Waits until `done(seen)` holds or `timeout` passes; returns whether it holds.
  bool wait(const std::function<bool(const Seen&)>& done, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return done(seen_); });
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  Seen seen_;
};

}  // namespace aquapath::dds
