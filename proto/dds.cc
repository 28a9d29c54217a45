// The RAII layer over Cyclone DDS's C API (see dds.h); Check() is the single place where dds_*
// return codes become exceptions.
#include "proto/dds.h"
#include "proto/bind_address.h"

#include <dds/ddsi/ddsi_cdrstream.h>
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <memory>

namespace spingrasp::dds {

namespace {

std::string ErrorMessage(const std::string& function, dds_return_t code, std::string_view context) {
  std::string message = function + ": " + dds_strretcode(code);
  if (!context.empty()) {
    message += " (";
    message += context;
    message += ")";
  }
  return message;
}

// Polling period of the matched-endpoint waits: discovery takes milliseconds at best.
constexpr auto kMatchPollPeriod = std::chrono::milliseconds(5);

template <typename Predicate>
bool PollUntil(Duration timeout, Predicate done) {
  const auto start = std::chrono::steady_clock::now();
  while (true) {
    if (done()) return true;
    const auto elapsed = std::chrono::steady_clock::now() - start;
    if (timeout != kInfinite && elapsed >= timeout) return false;
    std::this_thread::sleep_for(kMatchPollPeriod);
  }
}

}  // namespace

DdsError::DdsError(std::string function, dds_return_t code, std::string_view context)
    : std::runtime_error(ErrorMessage(function, code, context)), function_(std::move(function)), code_(code) {}

int32_t Check(int32_t rc, const char* function, std::string_view context) {
  if (rc < 0) throw DdsError(function, rc, context);
  return rc;
}

dds_duration_t ToDdsDuration(Duration d, std::string_view what) {
  if (d == kInfinite) return DDS_INFINITY;
  if (d.count() < 0) {
    throw std::invalid_argument(std::string(what) + ": negative duration " + std::to_string(d.count()) + " ns");
  }
  return static_cast<dds_duration_t>(d.count());
}

// ---------------------------------------------------------------- samples

void ThrowFieldError(std::string_view field, const std::string& what) {
  throw std::invalid_argument(std::string(field) + ": " + what);
}

void SetString(char*& field, std::string_view value, std::string_view field_name) {
  if (value.find('\0') != std::string_view::npos) ThrowFieldError(field_name, "contains a NUL character");
  auto* copy = static_cast<char*>(dds_alloc(value.size() + 1));
  std::memcpy(copy, value.data(), value.size());
  copy[value.size()] = '\0';
  dds_free(field);
  field = copy;
}

size_t SerializedSizeOf(const void* sample, const dds_topic_descriptor_t& descriptor) {
  // The writer's path: dds_stream_write with the type's ops, at the minimum XCDR version the type
  // allows (XCDR2 once any type in it is appendable), plus the encapsulation header.
  dds_ostream_t os;
  dds_ostream_init(&os, 0, dds_stream_minimum_xcdr_version(descriptor.m_ops));
  if (dds_stream_write(&os, static_cast<const char*>(sample), descriptor.m_ops) == nullptr) {
    // On failure (a bound exceeded) Cyclone 0.10 has already freed the stream's buffer without
    // clearing it: dds_ostream_fini here would free it twice.
    Check(DDS_RETCODE_BAD_PARAMETER, "dds_stream_write", descriptor.m_typename);
  }
  const size_t size = os.m_index;
  dds_ostream_fini(&os);
  constexpr size_t kEncapsulationHeader = 4;
  return size + kEncapsulationHeader;
}

// ---------------------------------------------------------------- QoS

Qos::Qos() : qos_(dds_create_qos()) {}
Qos::Qos(const Qos& other) : qos_(dds_create_qos()) {
  Check(dds_copy_qos(qos_, other.qos_), "dds_copy_qos");
}
Qos& Qos::operator=(const Qos& other) {
  if (this != &other) Check(dds_copy_qos(qos_, other.qos_), "dds_copy_qos");
  return *this;
}
// A moved-from Qos holds a fresh default policy set, so it stays usable.
Qos::Qos(Qos&& other) noexcept : qos_(other.qos_) { other.qos_ = dds_create_qos(); }
Qos& Qos::operator=(Qos&& other) noexcept {
  std::swap(qos_, other.qos_);
  return *this;
}
Qos::~Qos() { dds_delete_qos(qos_); }

Qos& Qos::Reliable(Duration max_blocking) {
  dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, ToDdsDuration(max_blocking, "Qos::Reliable max_blocking"));
  return *this;
}
Qos& Qos::BestEffort() {
  dds_qset_reliability(qos_, DDS_RELIABILITY_BEST_EFFORT, 0);
  return *this;
}
Qos& Qos::Volatile() {
  dds_qset_durability(qos_, DDS_DURABILITY_VOLATILE);
  return *this;
}
Qos& Qos::TransientLocal(int32_t depth) {
  if (depth < 1) throw std::invalid_argument("Qos::TransientLocal: depth " + std::to_string(depth) + " < 1");
  dds_qset_durability(qos_, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_durability_service(qos_, 0, DDS_HISTORY_KEEP_LAST, depth, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED);
  return *this;
}
Qos& Qos::KeepLast(int32_t depth) {
  if (depth < 1) throw std::invalid_argument("Qos::KeepLast: depth " + std::to_string(depth) + " < 1");
  dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, depth);
  return *this;
}
Qos& Qos::KeepAll() {
  dds_qset_history(qos_, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  return *this;
}
Qos& Qos::AutomaticLiveliness(Duration lease) {
  dds_qset_liveliness(qos_, DDS_LIVELINESS_AUTOMATIC, ToDdsDuration(lease, "Qos::AutomaticLiveliness lease"));
  return *this;
}
Qos& Qos::Deadline(Duration period) {
  dds_qset_deadline(qos_, ToDdsDuration(period, "Qos::Deadline period"));
  return *this;
}
Qos& Qos::AutoDispose(bool enabled) {
  dds_qset_writer_data_lifecycle(qos_, enabled);
  return *this;
}
Qos& Qos::UserData(std::string_view bytes) {
  dds_qset_userdata(qos_, bytes.data(), bytes.size());
  return *this;
}

Qos& Qos::Partition(const std::string& name) {
  dds_qset_partition1(qos_, name.c_str());
  return *this;
}

Qos ReliableQos(int32_t depth) {
  Qos qos;
  qos.Reliable().Volatile().KeepLast(depth);
  return qos;
}
Qos ReliableKeepAllQos() {
  Qos qos;
  qos.Reliable().Volatile().KeepAll();
  return qos;
}
Qos TransientLocalQos(int32_t depth) {
  Qos qos;
  qos.Reliable().TransientLocal(depth);
  return qos;
}

// ---------------------------------------------------------------- entities

Entity::Entity(Entity&& other) noexcept : handle_(other.handle_) { other.handle_ = 0; }
Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    Reset();
    handle_ = other.handle_;
    other.handle_ = 0;
  }
  return *this;
}
Entity::~Entity() { Reset(); }
void Entity::Reset() noexcept {
  // The result is ignored on purpose: the only failure is a handle its parent already deleted.
  if (handle_ > 0) dds_delete(handle_);
  handle_ = 0;
}

namespace {
// The bind policy must be in force before Cyclone opens the domain's sockets (bind_address.h), and
// with no configuration named the domain is made from the embedded loopback default, not Cyclone's
// (which listens on every interface).
dds_domainid_t WithBindPolicy(dds_domainid_t domain_id) {
  ApplyBindPolicy();
  if (NamedConfiguration()) return domain_id;
  if (domain_id == DDS_DOMAIN_DEFAULT) domain_id = 0;  // Cyclone's default id without a configuration
  const dds_entity_t domain = dds_create_domain(domain_id, kDefaultConfiguration);
  // PRECONDITION_NOT_MET: an earlier participant created it (explicit domains outlive participants).
  if (domain != DDS_RETCODE_PRECONDITION_NOT_MET) Check(domain, "dds_create_domain", "domain " + std::to_string(domain_id));
  return domain_id;
}
}  // namespace

Participant::Participant(dds_domainid_t domain_id, const Qos& qos)
    : Entity(Check(dds_create_participant(WithBindPolicy(domain_id), qos.get(), nullptr), "dds_create_participant",
                   "domain " + std::to_string(domain_id))) {}

TopicBase::TopicBase(const Participant& participant, const dds_topic_descriptor_t& descriptor,
                     const std::string& name, const Qos& qos)
    : Entity(Check(dds_create_topic(participant.handle(), &descriptor, name.c_str(), qos.get(), nullptr),
                   "dds_create_topic", name)) {}

WriterBase::WriterBase(const Participant& participant, const TopicBase& topic, const Qos& qos)
    : Entity(Check(dds_create_writer(participant.handle(), topic.handle(), qos.get(), nullptr), "dds_create_writer")) {}

void WriterBase::WriteRaw(const void* sample) const { Check(dds_write(handle(), sample), "dds_write"); }
void WriterBase::DisposeRaw(const void* sample) const { Check(dds_dispose(handle(), sample), "dds_dispose"); }
void WriterBase::UnregisterRaw(const void* sample) const {
  Check(dds_unregister_instance(handle(), sample), "dds_unregister_instance");
}

uint32_t WriterBase::MatchedReaders() const {
  dds_publication_matched_status_t status;
  Check(dds_get_publication_matched_status(handle(), &status), "dds_get_publication_matched_status");
  return status.current_count;
}

ReaderBase::ReaderBase(const Participant& participant, const TopicBase& topic, const Qos& qos)
    : Entity(Check(dds_create_reader(participant.handle(), topic.handle(), qos.get(), nullptr), "dds_create_reader")) {}

uint32_t ReaderBase::MatchedWriters() const {
  dds_subscription_matched_status_t status;
  Check(dds_get_subscription_matched_status(handle(), &status), "dds_get_subscription_matched_status");
  return status.current_count;
}

uint32_t ReaderBase::CollectRaw(bool take, uint32_t mask, std::vector<void*>& samples,
                                std::vector<dds_sample_info_t>& infos) const {
  // Non-null buffer pointers make Cyclone deserialize into our memory instead of lending its own,
  // so there is no loan to return and the caller owns (and frees) what was allocated.
  const size_t n = samples.size();
  const auto max = static_cast<uint32_t>(n);
  if (take) {
    return static_cast<uint32_t>(Check(dds_take_mask(handle(), samples.data(), infos.data(), n, max, mask), "dds_take_mask"));
  }
  return static_cast<uint32_t>(Check(dds_read_mask(handle(), samples.data(), infos.data(), n, max, mask), "dds_read_mask"));
}

GuardCondition::GuardCondition(const Participant& participant)
    : Entity(Check(dds_create_guardcondition(participant.handle()), "dds_create_guardcondition")) {}
void GuardCondition::Trigger() const { Check(dds_set_guardcondition(handle(), true), "dds_set_guardcondition"); }
bool GuardCondition::Triggered() const {
  bool triggered = false;
  Check(dds_read_guardcondition(handle(), &triggered), "dds_read_guardcondition");
  return triggered;
}
bool GuardCondition::TakeTriggered() const {
  bool triggered = false;
  Check(dds_take_guardcondition(handle(), &triggered), "dds_take_guardcondition");
  return triggered;
}

ReadCondition::ReadCondition(const ReaderBase& reader, uint32_t mask)
    : Entity(Check(dds_create_readcondition(reader.handle(), mask), "dds_create_readcondition")) {}

WaitSet::WaitSet(const Participant& participant)
    : Entity(Check(dds_create_waitset(participant.handle()), "dds_create_waitset")) {}

void WaitSet::Attach(const Entity& condition, dds_attach_t tag) {
  Check(dds_waitset_attach(handle(), condition.handle(), tag), "dds_waitset_attach");
  ++attached_;
}
void WaitSet::Detach(const Entity& condition) {
  Check(dds_waitset_detach(handle(), condition.handle()), "dds_waitset_detach");
  --attached_;
}

std::vector<dds_attach_t> WaitSet::Wait(Duration timeout) const {
  std::vector<dds_attach_t> triggered(attached_ == 0 ? 1 : attached_);
  const int32_t n = Check(dds_waitset_wait(handle(), triggered.data(), triggered.size(),
                                           ToDdsDuration(timeout, "WaitSet::Wait timeout")),
                          "dds_waitset_wait");
  triggered.resize(std::min(static_cast<size_t>(n), triggered.size()));
  return triggered;
}

// ---------------------------------------------------------------- signals

namespace {

// Signal handlers cannot carry state, so the pipe and the last signal live here (one
// ShutdownSignal at a time).
std::atomic<int> g_signal_pipe{-1};
volatile sig_atomic_t g_last_signal = 0;
std::atomic<bool> g_shutdown_installed{false};
struct sigaction g_previous_int;
struct sigaction g_previous_term;

constexpr char kSignalByte = 's';

extern "C" void HandleShutdownSignal(int signal_number) {
  const int saved_errno = errno;
  g_last_signal = signal_number;
  const int fd = g_signal_pipe.load();
  if (fd >= 0) {
    const char byte = kSignalByte;
    [[maybe_unused]] const ssize_t n = write(fd, &byte, 1);  // a full pipe already holds a wake-up
  }
  errno = saved_errno;
}

}  // namespace

ShutdownSignal::ShutdownSignal(const GuardCondition& guard) {
  bool expected = false;
  if (!g_shutdown_installed.compare_exchange_strong(expected, true)) {
    throw std::logic_error("ShutdownSignal: another instance is installed");
  }
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    g_shutdown_installed = false;
    throw std::runtime_error(std::string("ShutdownSignal: pipe2: ") + std::strerror(errno));
  }
  pipe_read_ = fds[0];
  pipe_write_ = fds[1];
  fcntl(pipe_write_, F_SETFL, fcntl(pipe_write_, F_GETFL) | O_NONBLOCK);
  g_last_signal = 0;
  g_signal_pipe = pipe_write_;

  const dds_entity_t guard_handle = guard.handle();
  const int read_fd = pipe_read_;
  try {
    watcher_ = std::thread([guard_handle, read_fd] {
      char byte = 0;
      while (true) {
        const ssize_t n = read(read_fd, &byte, 1);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return;  // the write end was closed: uninstalled
        try {
          Check(dds_set_guardcondition(guard_handle, true), "dds_set_guardcondition", "ShutdownSignal");
        } catch (const DdsError&) {
          return;  // the guard is gone, so nobody waits for it any more
        }
      }
    });
  } catch (...) {
    g_signal_pipe = -1;
    close(pipe_read_);
    close(pipe_write_);
    g_shutdown_installed = false;
    throw;
  }

  struct sigaction action;
  std::memset(&action, 0, sizeof(action));
  action.sa_handler = HandleShutdownSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, &g_previous_int);
  sigaction(SIGTERM, &action, &g_previous_term);
}

ShutdownSignal::~ShutdownSignal() {
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
  g_signal_pipe = -1;
  close(pipe_write_);  // the watcher's read() returns 0: it ends
  watcher_.join();
  close(pipe_read_);
  g_shutdown_installed = false;
}

int ShutdownSignal::signal_number() const { return g_last_signal; }

// ---------------------------------------------------------------- matched endpoints

bool WaitForReaders(const WriterBase& writer, uint32_t count, Duration timeout) {
  return PollUntil(timeout, [&] { return writer.MatchedReaders() >= count; });
}

bool WaitForWriters(const ReaderBase& reader, uint32_t count, Duration timeout) {
  return PollUntil(timeout, [&] { return reader.MatchedWriters() >= count; });
}

bool WaitForReaderWithUserData(const WriterBase& writer, std::string_view user_data, Duration timeout) {
  auto has_reader = [&] {
    const int32_t n = Check(dds_get_matched_subscriptions(writer.handle(), nullptr, 0), "dds_get_matched_subscriptions");
    std::vector<dds_instance_handle_t> readers(static_cast<size_t>(n));
    const int32_t m = Check(dds_get_matched_subscriptions(writer.handle(), readers.data(), readers.size()),
                            "dds_get_matched_subscriptions");
    readers.resize(std::min(readers.size(), static_cast<size_t>(m)));
    for (const dds_instance_handle_t reader : readers) {
      // Null when the reader unmatched in between: not the one we wait for.
      std::unique_ptr<dds_builtintopic_endpoint_t, void (*)(dds_builtintopic_endpoint_t*)> endpoint(
          dds_get_matched_subscription_data(writer.handle(), reader), dds_builtintopic_free_endpoint);
      if (endpoint == nullptr || endpoint->qos == nullptr) continue;
      void* value = nullptr;
      size_t size = 0;
      if (!dds_qget_userdata(endpoint->qos, &value, &size)) continue;
      const bool equal = std::string_view(static_cast<const char*>(value), size) == user_data;
      dds_free(value);
      if (equal) return true;
    }
    return false;
  };
  return PollUntil(timeout, has_reader);
}

}  // namespace spingrasp::dds
