// A small C++ RAII layer over Cyclone DDS's C API (Debian ships no C++ binding): participant, topic,
// writer, reader, waitset and conditions, QoS building, matched-endpoint waits, and a SIGINT/SIGTERM
// hook that wakes a waitset. Every dds_* return code goes through Check() (one place) and a failure
// becomes a DdsError naming the function. Samples and their ownership are in proto/sample.h.
#pragma once

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "proto/sample.h"

namespace spingrasp::dds {

// A failed dds_* call. what() is "<function>: <dds_strretcode text> (<context>)".
class DdsError : public std::runtime_error {
 public:
  DdsError(std::string function, dds_return_t code, std::string_view context);
  const std::string& function() const { return function_; }
  dds_return_t code() const { return code_; }

 private:
  std::string function_;
  dds_return_t code_;
};

// The one translation of dds_* return codes: returns `rc` when it is >= 0 (DDS_RETCODE_OK, entity
// handles and counts are all non-negative) and throws DdsError naming `function` otherwise.
int32_t Check(int32_t rc, const char* function, std::string_view context = {});

// Durations are std::chrono; kInfinite maps to DDS_INFINITY.
using Duration = std::chrono::nanoseconds;
inline constexpr Duration kInfinite = Duration::max();
// Throws std::invalid_argument for a negative duration.
dds_duration_t ToDdsDuration(Duration d, std::string_view what);

// Owner of a dds_qos_t. Setters return *this so a policy set reads as one expression:
//   Qos().Reliable().TransientLocal(1)
// A default-constructed Qos leaves every policy at Cyclone's default.
class Qos {
 public:
  Qos();
  Qos(const Qos& other);
  Qos& operator=(const Qos& other);
  Qos(Qos&& other) noexcept;
  Qos& operator=(Qos&& other) noexcept;
  ~Qos();

  const dds_qos_t* get() const { return qos_; }

  // RELIABLE; a write blocks at most `max_blocking` for history or WHC space, then throws.
  Qos& Reliable(Duration max_blocking = std::chrono::seconds(1));
  Qos& BestEffort();
  Qos& Volatile();
  // TRANSIENT_LOCAL and KEEP_LAST `depth` in both HISTORY and DURABILITY_SERVICE: late joiners get
  // what the durability service keeps (Cyclone's default: 1 per instance), not what HISTORY says,
  // so both are set together. depth >= 1.
  Qos& TransientLocal(int32_t depth = 1);
  Qos& KeepLast(int32_t depth);  // depth >= 1
  Qos& KeepAll();
  // AUTOMATIC liveliness: a writer (its process) that stops is noticed by readers after `lease`.
  Qos& AutomaticLiveliness(Duration lease);
  // A reader is told (REQUESTED_DEADLINE_MISSED) when an instance gets no sample within `period`.
  Qos& Deadline(Duration period);
  // WRITER_DATA_LIFECYCLE autodispose_unregistered_instances (DDS default true): whether an instance
  // is disposed when its writer unregisters it, is deleted, or is lost (the lease of a killed peer
  // expires). With true, readers see a dead worker's heartbeat as NOT_ALIVE_DISPOSED; with false,
  // as NOT_ALIVE_NO_WRITERS, which keeps "disposed" for an explicit, orderly goodbye.
  Qos& AutoDispose(bool enabled);
  // Opaque bytes visible to matched peers, e.g. a client id on a reply reader (see
  // WaitForReaderWithUserData).
  Qos& UserData(std::string_view bytes);
  // One PARTITION name (no wildcards meant): on a reader or writer created on a participant it is
  // the partition of its implicit subscriber or publisher; endpoints match only within a partition.
  Qos& Partition(const std::string& name);

 private:
  dds_qos_t* qos_;
};

// Presets. Readers and writers of one topic use the same preset so that their QoS match.
Qos ReliableQos(int32_t depth = 1);        // reliable, volatile, KEEP_LAST depth (per instance)
Qos ReliableKeepAllQos();                  // reliable, volatile, KEEP_ALL
Qos TransientLocalQos(int32_t depth = 1);  // reliable, transient-local, KEEP_LAST depth per instance

// Base of every entity: owns one handle and deletes it (and so its children) on destruction.
// Deleting a participant deletes its topics, readers, writers, conditions and waitsets; their own
// destructors then find the handle gone, which is fine, so destructors ignore dds_delete's result.
class Entity {
 public:
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& other) noexcept;
  Entity& operator=(Entity&& other) noexcept;
  virtual ~Entity();

  dds_entity_t handle() const { return handle_; }
  // Deletes the entity now (and its children); handle() becomes 0.
  void Reset() noexcept;

 protected:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}

 private:
  dds_entity_t handle_ = 0;
};

// A domain participant. Cyclone reads its configuration itself from CYCLONEDDS_URI (e.g.
// file:///.../deploy/cyclonedds-loopback.xml) when the first participant of a domain is created;
// with CYCLONEDDS_URI unset the domain is created from the loopback default (bind_address.h).
class Participant : public Entity {
 public:
  explicit Participant(dds_domainid_t domain_id = DDS_DOMAIN_DEFAULT, const Qos& qos = Qos());
};

class TopicBase : public Entity {
 protected:
  TopicBase(const Participant& participant, const dds_topic_descriptor_t& descriptor,
            const std::string& name, const Qos& qos);
};

// A topic of the generated C type T (MessageTraits<T>, proto/messages.h, gives its descriptor,
// default name and QoS).
template <typename T>
class Topic : public TopicBase {
 public:
  explicit Topic(const Participant& participant, const std::string& name = MessageTraits<T>::kTopicName,
                 const Qos& qos = MessageTraits<T>::DefaultQos())
      : TopicBase(participant, MessageTraits<T>::Descriptor(), name, qos) {}
};

class WriterBase : public Entity {
 public:
  // Readers currently matched (PUBLICATION_MATCHED current_count).
  uint32_t MatchedReaders() const;

 protected:
  WriterBase(const Participant& participant, const TopicBase& topic, const Qos& qos);
  void WriteRaw(const void* sample) const;
  void DisposeRaw(const void* sample) const;
  void UnregisterRaw(const void* sample) const;
};

// A writer. RELIABLE holds only while a reader is matched: a sample written before the reader
// matched is lost for a volatile topic (wait with WaitForReaders, or acknowledge at application
// level and re-send).
template <typename T>
class Writer : public WriterBase {
 public:
  Writer(const Participant& participant, const Topic<T>& topic, const Qos& qos = MessageTraits<T>::DefaultQos())
      : WriterBase(participant, topic, qos) {}
  // Serializes `sample` (dds_write); throws DdsError (BAD_PARAMETER for a sequence or string above
  // its bound, TIMEOUT when reliable back-pressure lasted longer than max_blocking).
  void Write(const T& sample) const { WriteRaw(&sample); }
  // Ends the instance whose key fields `sample` carries (readers see NOT_ALIVE_DISPOSED).
  void Dispose(const T& sample) const { DisposeRaw(&sample); }
  // Drops this writer's interest in the instance (frees it in readers once no writer has it).
  void Unregister(const T& sample) const { UnregisterRaw(&sample); }
};

// One taken or read sample with its sample info. For an invalid sample (info.valid_data false:
// dispose or no-writers notification) only the key fields of `sample` are set.
template <typename T>
struct Received {
  Owned<T> sample;
  dds_sample_info_t info;
  bool valid() const { return info.valid_data; }
};

class ReaderBase : public Entity {
 public:
  // Writers currently matched (SUBSCRIPTION_MATCHED current_count).
  uint32_t MatchedWriters() const;

 protected:
  ReaderBase(const Participant& participant, const TopicBase& topic, const Qos& qos);
  // Takes (or reads) up to `max_samples` into `samples`, which the caller zero-initialised, and
  // fills `infos`; returns the number obtained.
  uint32_t CollectRaw(bool take, uint32_t mask, std::vector<void*>& samples,
                      std::vector<dds_sample_info_t>& infos) const;
};

// A reader. Samples are deserialized into memory this layer owns (no loans): each comes back as an
// Owned<T> whose strings and sequences are freed with dds_sample_free when it goes.
template <typename T>
class Reader : public ReaderBase {
 public:
  Reader(const Participant& participant, const Topic<T>& topic, const Qos& qos = MessageTraits<T>::DefaultQos())
      : ReaderBase(participant, topic, qos) {}

  // Takes up to `max_samples` and returns the valid ones; invalid samples (instance state
  // notifications) are taken and dropped.
  std::vector<Owned<T>> Take(uint32_t max_samples = 64) const {
    std::vector<Owned<T>> out;
    for (auto& r : Collect(true, DDS_ANY_STATE, max_samples)) {
      if (r.valid()) out.push_back(std::move(r.sample));
    }
    return out;
  }
  // Takes up to `max_samples` in the states of `mask` (DDS_ANY_STATE, or e.g.
  // DDS_NOT_ALIVE_NO_WRITERS_INSTANCE_STATE | DDS_ANY_SAMPLE_STATE | DDS_ANY_VIEW_STATE), invalid
  // samples included.
  std::vector<Received<T>> TakeWithInfo(uint32_t max_samples = 64, uint32_t mask = DDS_ANY_STATE) const {
    return Collect(true, mask, max_samples);
  }
  // As TakeWithInfo, but the samples stay in the reader (marked read).
  std::vector<Received<T>> ReadWithInfo(uint32_t max_samples = 64, uint32_t mask = DDS_ANY_STATE) const {
    return Collect(false, mask, max_samples);
  }

 private:
  std::vector<Received<T>> Collect(bool take, uint32_t mask, uint32_t max_samples) const {
    if (max_samples == 0) throw std::invalid_argument("Reader: max_samples must be >= 1");
    std::vector<T> buffer(max_samples);  // value-initialised: empty strings and sequences
    std::vector<void*> pointers(max_samples);
    for (uint32_t i = 0; i < max_samples; ++i) pointers[i] = &buffer[i];
    std::vector<dds_sample_info_t> infos(max_samples);
    const uint32_t n = CollectRaw(take, mask, pointers, infos);
    std::vector<Received<T>> out;
    out.reserve(n);
    for (uint32_t i = 0; i < n; ++i) out.push_back(Received<T>{Owned<T>::Adopt(buffer[i]), infos[i]});
    return out;
  }
};

// A condition a thread (or ShutdownSignal) triggers to wake a waitset.
class GuardCondition : public Entity {
 public:
  explicit GuardCondition(const Participant& participant);
  void Trigger() const;
  bool Triggered() const;
  // Returns whether it was triggered and resets it.
  bool TakeTriggered() const;
};

// Triggers a waitset while the reader holds samples in the states of `mask`.
class ReadCondition : public Entity {
 public:
  explicit ReadCondition(const ReaderBase& reader, uint32_t mask = DDS_ANY_STATE);
};

class WaitSet : public Entity {
 public:
  explicit WaitSet(const Participant& participant);
  // `tag` is returned by Wait() when `condition` triggers.
  void Attach(const Entity& condition, dds_attach_t tag);
  void Detach(const Entity& condition);
  // Blocks until an attached condition triggers or `timeout` passes; returns the tags of the
  // triggered conditions (empty on timeout).
  std::vector<dds_attach_t> Wait(Duration timeout) const;

 private:
  size_t attached_ = 0;
};

// While alive, SIGINT and SIGTERM trigger `guard` (e.g. attached to the daemon's waitset) instead of
// killing the process; the previous handlers come back on destruction. The handler only writes a
// byte to a pipe (async-signal-safe) and a watcher thread triggers the guard, because
// dds_set_guardcondition takes locks and must not run inside a signal handler. One instance at a
// time (a second throws std::logic_error); destroy it before the guard.
class ShutdownSignal {
 public:
  explicit ShutdownSignal(const GuardCondition& guard);
  ~ShutdownSignal();
  ShutdownSignal(const ShutdownSignal&) = delete;
  ShutdownSignal& operator=(const ShutdownSignal&) = delete;
  // The last signal received, 0 if none.
  int signal_number() const;

 private:
  int pipe_read_ = -1;
  int pipe_write_ = -1;
  std::thread watcher_;
};

// Matched-endpoint waits, for "a sample written before the reader matched is lost". They poll the
// matched status every few milliseconds (no waitset on the writer, so its status mask stays as it
// was) and return false when `timeout` passes first.
bool WaitForReaders(const WriterBase& writer, uint32_t count, Duration timeout);
bool WaitForWriters(const ReaderBase& reader, uint32_t count, Duration timeout);
// Waits until a matched reader carries USER_DATA equal to `user_data` (request/reply: the client
// sets its client id on its reply reader, the daemon waits for that reader before replying).
bool WaitForReaderWithUserData(const WriterBase& writer, std::string_view user_data, Duration timeout);

}  // namespace spingrasp::dds
