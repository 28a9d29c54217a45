// Ownership of idlc-generated C samples and safe access to their strings and sequences.
//
// The approach: keep the generated C structs (no parallel C++ structs to keep in sync) and wrap each
// in Owned<T>, which frees the sample's strings and sequences with dds_sample_free(DDS_FREE_CONTENTS)
// when it goes. The invariant is that every pointer inside an Owned<T> was allocated by Cyclone's
// allocator: by the deserializer (Reader::Take) or by the Set*/Resize* helpers below. Do not point an
// Owned sample's fields at memory you own; for a one-off write a plain stack T whose char* fields
// point at std::string::c_str() is fine, as dds_write only reads them.
//
// Bounded IDL strings are char[N + 1] arrays in C, unbounded ones are char*; IDL bounds on strings
// and sequences are enforced by the Set* helpers (std::invalid_argument naming the field), by
// dds_write (BAD_PARAMETER) and by the deserializer (an oversize sample from a peer is dropped).
#pragma once

#include <dds/dds.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace spingrasp::dds {

class Qos;

// Specialised for each topic type in proto/messages.h:
//   static const dds_topic_descriptor_t& Descriptor();
//   static constexpr const char* kTopicName;
//   static Qos DefaultQos();
template <typename T>
struct MessageTraits;

// Specialised for each sequence typedef in proto/messages.h:
//   static constexpr uint32_t kBound;                    // the IDL bound
//   static void FreeElementContents(Element&) noexcept;  // frees what an element owns
template <typename Seq>
struct SequenceTraits;

template <typename Seq>
using SequenceElement = std::remove_pointer_t<decltype(std::declval<Seq&>()._buffer)>;

// A generated C sample that owns its strings and sequences. Move-only.
template <typename T>
class Owned {
 public:
  Owned() noexcept : value_{} {}
  Owned(Owned&& other) noexcept : value_(other.value_) { other.value_ = T{}; }
  Owned& operator=(Owned&& other) noexcept {
    if (this != &other) {
      Free();
      value_ = other.value_;
      other.value_ = T{};
    }
    return *this;
  }
  Owned(const Owned&) = delete;
  Owned& operator=(const Owned&) = delete;
  ~Owned() { Free(); }

  // Takes over a sample whose contents Cyclone allocated (e.g. one dds_take deserialized into);
  // `raw` is left zeroed.
  static Owned Adopt(T& raw) noexcept {
    Owned owned;
    owned.value_ = raw;
    raw = T{};
    return owned;
  }

  T& get() { return value_; }
  const T& get() const { return value_; }
  T* operator->() { return &value_; }
  const T* operator->() const { return &value_; }
  T& operator*() { return value_; }
  const T& operator*() const { return value_; }

  // Frees the contents and zeroes the sample.
  void Reset() noexcept {
    Free();
    value_ = T{};
  }

 private:
  void Free() noexcept { dds_sample_free(&value_, &MessageTraits<T>::Descriptor(), DDS_FREE_CONTENTS); }
  T value_;
};

// Throws std::invalid_argument: "<field>: <what>".
[[noreturn]] void ThrowFieldError(std::string_view field, const std::string& what);

// ---- strings

// Bounded string (char[N] holding at most N - 1 characters).
template <size_t N>
void SetString(char (&field)[N], std::string_view value, std::string_view field_name) {
  static_assert(N >= 1, "a bounded string field holds its terminator");
  if (value.size() > N - 1) {
    ThrowFieldError(field_name, "length " + std::to_string(value.size()) + " exceeds the bound " +
                                    std::to_string(N - 1));
  }
  if (value.find('\0') != std::string_view::npos) ThrowFieldError(field_name, "contains a NUL character");
  std::memcpy(field, value.data(), value.size());
  field[value.size()] = '\0';
}

// A bounded string's text; safe on an unterminated array (stops at N).
template <size_t N>
std::string_view GetString(const char (&field)[N]) {
  return std::string_view(field, strnlen(field, N));
}

// Unbounded string owned by the sample: frees the old text, stores a copy of `value`.
void SetString(char*& field, std::string_view value, std::string_view field_name);

// An unbounded string's text; "" for a null pointer (dds_write sends null as "").
inline std::string_view GetString(const char* field) { return field == nullptr ? std::string_view() : field; }

// ---- sequences

// Frees the elements' contents and the buffer, leaving an empty sequence.
template <typename Seq>
void ClearSequence(Seq& seq) noexcept {
  if (seq._buffer != nullptr) {
    for (uint32_t i = 0; i < seq._length; ++i) SequenceTraits<Seq>::FreeElementContents(seq._buffer[i]);
    if (seq._release) dds_free(seq._buffer);
  }
  seq._buffer = nullptr;
  seq._length = 0;
  seq._maximum = 0;
  seq._release = false;
}

// Replaces the contents with `n` zero-initialised elements and returns a pointer to the first.
template <typename Seq>
SequenceElement<Seq>* ResizeSequence(Seq& seq, size_t n, std::string_view field_name) {
  if (n > SequenceTraits<Seq>::kBound) {
    ThrowFieldError(field_name, std::to_string(n) + " elements exceed the bound " +
                                    std::to_string(SequenceTraits<Seq>::kBound));
  }
  ClearSequence(seq);
  if (n == 0) return nullptr;
  auto* buffer = static_cast<SequenceElement<Seq>*>(dds_alloc(n * sizeof(SequenceElement<Seq>)));
  std::memset(static_cast<void*>(buffer), 0, n * sizeof(SequenceElement<Seq>));
  seq._buffer = buffer;
  seq._length = static_cast<uint32_t>(n);
  seq._maximum = static_cast<uint32_t>(n);
  seq._release = true;
  return buffer;
}

// Sets a sequence of numbers (or other plain elements) from `values`.
template <typename Seq, typename U>
void SetSequence(Seq& seq, const std::vector<U>& values, std::string_view field_name) {
  static_assert(std::is_trivially_copyable_v<SequenceElement<Seq>>, "SetSequence copies plain elements");
  SequenceElement<Seq>* out = ResizeSequence(seq, values.size(), field_name);
  for (size_t i = 0; i < values.size(); ++i) out[i] = static_cast<SequenceElement<Seq>>(values[i]);
}

// A copy of a sequence of numbers.
template <typename Seq>
std::vector<SequenceElement<Seq>> ToVector(const Seq& seq) {
  if (seq._length == 0 || seq._buffer == nullptr) return {};
  return std::vector<SequenceElement<Seq>>(seq._buffer, seq._buffer + seq._length);
}

// ---- sizes

// The CDR size in bytes of `sample` as a writer serializes it (XCDR2 for our @appendable types),
// including the 4-byte encapsulation header; RTPS headers and fragmentation come on top.
size_t SerializedSizeOf(const void* sample, const dds_topic_descriptor_t& descriptor);

template <typename T>
size_t SerializedSize(const T& sample) {
  return SerializedSizeOf(&sample, MessageTraits<T>::Descriptor());
}

}  // namespace spingrasp::dds
