// Reference inputs and the reports of non-crash findings (see fuzz_util.h).
#include "fuzz/fuzz_util.h"

#include <cxxabi.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <typeinfo>

#ifndef SPINGRASP_SOURCE_DIR
#error "SPINGRASP_SOURCE_DIR must be defined by fuzz/CMakeLists.txt"
#endif

namespace spingrasp::fuzz {

std::string ReadRepoFile(const std::string& relative) {
  const std::string path = std::string(SPINGRASP_SOURCE_DIR) + "/" + relative;
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in || text.str().empty()) {
    std::fprintf(stderr, "fuzz: cannot read the reference input %s\n", path.c_str());
    std::abort();
  }
  return text.str();
}

void Unexpected(const char* entry, const std::exception& e) {
  int status = 0;
  std::unique_ptr<char, void (*)(void*)> name(abi::__cxa_demangle(typeid(e).name(), nullptr, nullptr, &status),
                                              std::free);
  std::fprintf(stderr, "FINDING: %s threw an undocumented exception %s: %s\n", entry,
               status == 0 && name ? name.get() : typeid(e).name(), e.what());
  std::abort();
}

void UnexpectedUnknown(const char* entry) {
  std::fprintf(stderr, "FINDING: %s threw a non-std::exception\n", entry);
  std::abort();
}

void PropertyFailed(const char* entry, const std::string& what) {
  std::fprintf(stderr, "FINDING: %s: %s\n", entry, what.c_str());
  std::abort();
}

}  // namespace spingrasp::fuzz
