#pragma once
/// One DDS participant per process (RAII), with typed writers and inboxes. Every QoS starts from
/// the Fast DDS XML defaults (FASTRTPS_DEFAULT_PROFILES_FILE, e.g. deploy/fastdds_profiles.xml),
/// then participant.cpp sets only what the system needs, in one place (docs/dds.md, "QoS"):
/// every endpoint RELIABLE, TRANSIENT_LOCAL (a reader that matches late still gets the
/// writer's history, so no order or frame is lost to discovery), unlimited resource limits; writers
/// keep the last kWriterHistory samples (or the depth their creator asks for: kStepHistory for the
/// emulator's per-node writers), so that their memory does not grow with the run; readers keep all
/// until their inbox takes them;
/// the network from the environment (NetworkConfig), by default UDPv4 on 127.0.0.1 only (no
/// shared-memory segments to leave behind, no traffic off the host) with unicast discovery on
/// loopback.

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "dds/topics.h"

namespace aquapath::dds {

/// Writer history depths (KEEP_LAST), the one place they are set. A reliable KEEP_LAST writer
/// drops its oldest sample when full, acknowledged or not, so a depth must exceed what a writer
/// can have unacknowledged, and what a late-matching reader must still find:
/// - kWriterHistory, every writer by default: orders (a few per sub-run), the emulator's link
///   statistics (a burst of one per node per sub-run, for DDS tools: one that falls further
///   behind loses the oldest).
/// - node_writer_depth(K), a node process hosting K agents: hellos and results (one per hosted
///   node per sub-run, in a burst), replies and modem/tx frames (one step per hosted node at a
///   time, each with a few frames).
/// - kStepHistory, the emulator's per-node step and modem/rx writers: a node has one step at a
///   time (its next step waits for its reply), so one sample is ever unacknowledged.
inline constexpr int kWriterHistory = 64;
inline constexpr int kStepHistory = 4;
inline int node_writer_depth(std::size_t hosted) { return kWriterHistory + 8 * static_cast<int>(hosted); }

namespace fdds = eprosima::fastdds::dds;

/// How a writer publishes. kSynchronous sends on the writing thread (no hand-off to Fast DDS'
/// sender thread: one wake-up less per sample on the lock-step's hot path), for samples that
/// always fit one datagram (steps, replies, frames, hellos); kAsynchronous fragments large ones
/// (orders, results).
enum class Publish : std::uint8_t { kAsynchronous, kSynchronous };

/// Wakes one waiting thread whenever any of its inboxes receives a sample.
class Signal {
 public:
  void notify() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++count_;
    }
    cv_.notify_all();
  }
  std::uint64_t count() {
    std::lock_guard<std::mutex> lock(mutex_);
    return count_;
  }
  /// Waits until the count moves past `seen` or `timeout` passes.
  void wait(std::uint64_t seen, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, timeout, [&] { return count_ != seen; });
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::uint64_t count_ = 0;
};

/// Notifies a Signal whenever the writer it listens to matches or unmatches a reader (start-up
/// waits for the run's endpoints to match instead of sleeping).
class MatchSignal : public fdds::DataWriterListener {
 public:
  explicit MatchSignal(Signal* signal) : signal_(signal) {}
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus&) override { signal_->notify(); }

 private:
  Signal* signal_;
};

/// Samples of one type as they arrive, for a thread that waits on them. Listener callbacks only
/// queue the sample and notify (STYLE.md).
template <typename T>
class Inbox : public fdds::DataReaderListener {
 public:
  explicit Inbox(Signal* signal = nullptr) : signal_(signal) {}
  /// A writer matched (or unmatched) this reader: waiters may be waiting for it (start-up).
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus&) override {
    if (signal_) signal_->notify();
  }
  void on_data_available(fdds::DataReader* reader) override {
    T sample;
    fdds::SampleInfo info;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) queue_.push_back(sample);
      }
    }
    cv_.notify_all();
    if (signal_) signal_->notify();
  }
  /// Removes and returns the first sample that satisfies `pred`, without waiting.
  std::optional<T> try_take(const std::function<bool(const T&)>& pred) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = queue_.begin(); it != queue_.end(); ++it) {
      if (pred(*it)) {
        std::optional<T> out(std::move(*it));
        queue_.erase(it);
        return out;
      }
    }
    return std::nullopt;
  }
  /// Drops the samples that satisfy `pred` (stale ones).
  void drop(const std::function<bool(const T&)>& pred) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = queue_.begin(); it != queue_.end();) it = pred(*it) ? queue_.erase(it) : std::next(it);
  }
  /// Removes and returns the first sample that satisfies `pred`, waiting up to `timeout`.
  std::optional<T> take(const std::function<bool(const T&)>& pred, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    std::optional<T> out;
    cv_.wait_for(lock, timeout, [&] {
      for (auto it = queue_.begin(); it != queue_.end(); ++it) {
        if (pred(*it)) {
          out = std::move(*it);
          queue_.erase(it);
          return true;
        }
      }
      return false;
    });
    return out;
  }
  /// Wakes waiters (shutdown).
  void poke() { cv_.notify_all(); }
  /// Samples queued, not taken yet (diagnostics).
  std::size_t size() {
    std::lock_guard<std::mutex> lock(mutex_);
    return queue_.size();
  }

 private:
  Signal* signal_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<T> queue_;
};

/// DDS Security (deploy/run.sh --secure): when AQUAPATH_SECURE_DIR names deploy/pki.sh's folder,
/// the participant authenticates as AQUAPATH_SECURE_ID (builtin PKI-DH), is held to the signed
/// governance and permissions (builtin Access-Permissions) and encrypts (builtin AES-GCM-GMAC).
void add_security(fdds::DomainParticipantQos& qos);

/// True in a secure run (AQUAPATH_SECURE_DIR set).
bool secure();

/// Ends the process with exit_code::kShutdownHung unless it has ended by itself within
/// AQUAPATH_SHUTDOWN_TIMEOUT_S seconds (default: 10 s + kShutdownPerEndpoint_s per endpoint the
/// participant deletes): Fast DDS can hang deleting a participant.
void arm_shutdown_watchdog(std::size_t endpoints = 0);

/// Deleting an endpoint is not free: Fast DDS 2.9 removes each from the message receiver under a
/// lock that its receive threads hold while they process the departures of the other participants.
/// The 1 000-sensor emulator (~7 000 writers) took 12-22 s (README, "1 000 sensors distributed").
inline constexpr double kShutdownPerEndpoint_s = 0.005;

/// Where a participant's traffic goes, from the environment that deploy/run.sh sets from its options
/// (docs/dds.md, "Network"). Nothing set: UDPv4 on 127.0.0.1, initial peer 127.0.0.1.
struct NetworkConfig {
  /// AQUAPATH_INTERFACE: the only IPv4 address the participant sends and listens on. Empty: the XML
  /// profile's transports if it has any, else 127.0.0.1.
  std::string interface;
  /// AQUAPATH_PEERS (comma-separated IPv4 addresses): the initial peers of simple discovery. Empty:
  /// the XML profile's if it has any, else the interface (127.0.0.1).
  std::vector<std::string> peers;
  /// AQUAPATH_DISCOVERY_SERVER (HOST:PORT, HOST an IPv4 address, or PORT alone for 127.0.0.1):
  /// discovery through fast-discovery-server -i 0 there instead of simple discovery.
  std::string server_host;
  int server_port = 0;  // 0: simple discovery
  /// AQUAPATH_ROS2=1: ROS 2 topic and type names (topics.h, ros2_topic and ros2_type), no partitions.
  bool ros2 = false;
};

/// The configuration from this process's environment; throws std::invalid_argument naming the
/// variable and the bad value.
NetworkConfig network_from_env();

/// The process's participant; creating it throws on failure, destroying it deletes its entities.
class Participant {
 public:
  /// `name` is the participant's name; its QoS is the XML default participant profile plus what
  /// `net` (default: from the environment) and the system need.
  Participant(int domain, const std::string& name);
  /// `listener`, if given, hears the participant's discovery (a test's or a tool's probe).
  Participant(int domain, const std::string& name, const NetworkConfig& net,
              fdds::DomainParticipantListener* listener = nullptr);
  ~Participant();
  /// Deletes every entity and the participant now (before the listeners they call go away); a
  /// watchdog ends the process if Fast DDS hangs doing so (it can, during discovery churn).
  void close();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  /// Registers type `PubSub` (once) and returns a writer of `topic` on `channel`, i.e. on the DDS
  /// topic channel_topic(topic, channel) (in ROS 2 naming ros2_topic(topic, channel)) in no
  /// partition, that keeps the last `depth` samples.
  /// `publish` (default asynchronous) as above; `listener`, if given, hears its matches.
  template <typename PubSub>
  fdds::DataWriter* writer(const std::string& topic, const std::string& channel, int depth = kWriterHistory,
                           Publish publish = Publish::kAsynchronous, fdds::DataWriterListener* listener = nullptr) {
    fdds::Topic* t = topic_for<PubSub>(topic, channel);
    fdds::Publisher* p = publisher();
    fdds::DataWriter* w = p->create_datawriter(t, writer_qos(*p, depth, publish), listener);
    if (!w) throw std::runtime_error("cannot create a writer on " + t->get_name());
    ++endpoints_;
    return w;
  }
  /// A reader of `topic` on `channel` (as above) that feeds `inbox` (which must outlive the
  /// participant).
  template <typename PubSub, typename T>
  fdds::DataReader* reader(const std::string& topic, const std::string& channel, Inbox<T>& inbox) {
    fdds::Topic* t = topic_for<PubSub>(topic, channel);
    fdds::Subscriber* s = subscriber();
    fdds::DataReader* r = s->create_datareader(t, reader_qos(*s), &inbox);
    if (!r) throw std::runtime_error("cannot create a reader on " + t->get_name());
    ++endpoints_;
    return r;
  }
  /// The Fast DDS participant (to read its QoS, or for discovery information).
  const fdds::DomainParticipant* get() const { return participant_; }
  const NetworkConfig& network() const { return net_; }

  /// The QoS of this process's endpoints: the XML defaults of `publisher` / `subscriber` plus what
  /// the protocol needs (participant.cpp, the only place that sets QoS).
  static fdds::DataWriterQos writer_qos(const fdds::Publisher& publisher, int depth,
                                        Publish publish = Publish::kAsynchronous);
  static fdds::DataReaderQos reader_qos(const fdds::Subscriber& subscriber);

 private:
  template <typename PubSub>
  fdds::Topic* topic_for(const std::string& topic, const std::string& channel) {
    const std::string name = net_.ros2 ? ros2_topic(topic, channel) : channel_topic(topic, channel);
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    fdds::TypeSupport type(new PubSub());
    // ROS 2 naming registers the same type (the same serialized bytes) under the name ROS 2 expects.
    if (net_.ros2) type->setName(ros2_type(type->getName()).c_str());
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("cannot register type for " + name);
    }
    fdds::Topic* t = participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (!t) throw std::runtime_error("cannot create topic " + name);
    topics_[name] = t;
    return t;
  }
  fdds::Publisher* publisher();
  fdds::Subscriber* subscriber();

  NetworkConfig net_;
  fdds::DomainParticipant* participant_ = nullptr;
  std::size_t endpoints_ = 0;  ///< writers and readers created (the shutdown watchdog's bound)
  std::map<std::string, fdds::Topic*> topics_;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
};

}  // namespace aquapath::dds
