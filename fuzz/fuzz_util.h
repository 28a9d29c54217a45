// What every fuzz target shares: the repository's files (reference inputs) and how a finding that is
// not a crash (an exception of an undocumented type) is reported, so that libFuzzer saves the input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

namespace spingrasp::fuzz {

// The bytes of the repository file at `relative` (e.g. "scenarios/reference/servicer.urdf"); aborts
// when it cannot be read, since a target without its reference input fuzzes nothing.
std::string ReadRepoFile(const std::string& relative);

// Prints the exception's dynamic type and what() with `entry` (the entry point that threw) and
// aborts: an exception that the entry point does not document is a finding.
[[noreturn]] void Unexpected(const char* entry, const std::exception& e);
[[noreturn]] void UnexpectedUnknown(const char* entry);
// A broken property (e.g. a round trip that does not give back its input): prints and aborts.
[[noreturn]] void PropertyFailed(const char* entry, const std::string& what);

inline std::string Text(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace spingrasp::fuzz

// Closes a try block: documented exception types are caught before it by the target; everything else
// is a finding.
#define SPINGRASP_FUZZ_UNEXPECTED(entry)                                  \
  catch (const std::exception& e) { ::spingrasp::fuzz::Unexpected(entry, e); } \
  catch (...) { ::spingrasp::fuzz::UnexpectedUnknown(entry); }
