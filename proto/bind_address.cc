// The loopback bind policy (bind_address.h): reading the configuration, and the bind(2) that Cyclone's
// calls resolve to (defined here, linked into every executable through dds::Participant).
#include "proto/bind_address.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>
#include <vector>

namespace spingrasp::dds {
namespace {

// The IPv4 address (network order) that replaces INADDR_ANY in UDP binds; 0: none.
std::atomic<std::uint32_t> g_bind_address{0};

std::string ExpandEnvironment(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    if (text.compare(i, 2, "${") != 0) {
      out += text[i++];
      continue;
    }
    const std::size_t end = text.find('}', i);
    if (end == std::string::npos) {
      out += text.substr(i);
      break;
    }
    std::string name = text.substr(i + 2, end - i - 2), fallback;
    const std::size_t dash = name.find(":-");
    if (dash != std::string::npos) {
      fallback = name.substr(dash + 2);
      name = name.substr(0, dash);
    }
    const char* value = std::getenv(name.c_str());
    out += value != nullptr && *value != '\0' ? std::string(value) : fallback;
    i = end + 1;
  }
  return out;
}

std::optional<std::string> Attribute(const std::string& element, const std::string& name) {
  const std::string key = " " + name + "=";
  const std::size_t at = element.find(key);
  if (at == std::string::npos) return std::nullopt;
  const std::size_t open = at + key.size();
  if (open >= element.size() || (element[open] != '"' && element[open] != '\'')) return std::nullopt;
  const std::size_t close = element.find(element[open], open + 1);
  if (close == std::string::npos) return std::nullopt;
  return element.substr(open + 1, close - open - 1);
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool IsLoopback(const std::string& value) {
  const std::string v = Lower(value);
  return v == "lo" || v == "localhost" || v.rfind("127.", 0) == 0;
}

std::string Trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r\n") - a + 1);
}

}  // namespace

std::optional<std::string> LoopbackBindAddress(const std::string& cyclonedds_uri) {
  std::vector<std::string> documents;
  std::stringstream entries(cyclonedds_uri);
  for (std::string entry; std::getline(entries, entry, ',');) {
    entry = Trim(entry);
    if (entry.empty()) continue;
    if (entry.rfind("file://", 0) == 0) {
      std::ifstream f(entry.substr(7));
      if (!f) return std::nullopt;
      std::stringstream s;
      s << f.rdbuf();
      documents.push_back(ExpandEnvironment(s.str()));
    } else {
      documents.push_back(ExpandEnvironment(entry));
    }
  }
  int interfaces = 0;
  bool all_loopback = true;
  std::optional<bool> allow_multicast;  // later documents refine earlier ones: the last one counts
  for (const std::string& doc : documents) {
    // Comments may mention elements; drop them first.
    std::string xml;
    for (std::size_t i = 0; i < doc.size();) {
      const std::size_t start = doc.find("<!--", i);
      if (start == std::string::npos) {
        xml += doc.substr(i);
        break;
      }
      xml += doc.substr(i, start - i);
      const std::size_t end = doc.find("-->", start);
      i = end == std::string::npos ? doc.size() : end + 3;
    }
    for (std::size_t at = xml.find("<NetworkInterface"); at != std::string::npos;
         at = xml.find("<NetworkInterface", at + 1)) {
      const std::size_t close = xml.find('>', at);
      if (close == std::string::npos) return std::nullopt;
      std::string element = xml.substr(at, close - at);
      if (element.rfind("<NetworkInterfaceAddress", 0) == 0) {
        const std::size_t end = xml.find('<', close);
        if (end == std::string::npos) return std::nullopt;
        ++interfaces;
        all_loopback = all_loopback && IsLoopback(Trim(xml.substr(close + 1, end - close - 1)));
        continue;
      }
      std::replace_if(element.begin(), element.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)); }, ' ');
      ++interfaces;
      const auto name = Attribute(element, "name"), address = Attribute(element, "address");
      const auto multicast = Attribute(element, "multicast");
      const bool loopback = (name || address) && (!name || IsLoopback(*name)) && (!address || IsLoopback(*address));
      all_loopback = all_loopback && loopback && !(multicast && Lower(*multicast) == "true");
    }
    for (std::size_t at = xml.find("<AllowMulticast>"); at != std::string::npos;
         at = xml.find("<AllowMulticast>", at + 1)) {
      const std::size_t end = xml.find('<', at + 16);
      if (end == std::string::npos) return std::nullopt;
      allow_multicast = Lower(Trim(xml.substr(at + 16, end - at - 16))) != "false";
    }
  }
  if (interfaces == 0 || !all_loopback || !allow_multicast.has_value() || *allow_multicast) return std::nullopt;
  return std::string("127.0.0.1");
}

std::optional<std::string> ApplyBindPolicy() {
  static std::once_flag once;
  static std::optional<std::string> address;
  std::call_once(once, [] {
    const char* uri = std::getenv("CYCLONEDDS_URI");
    if (uri == nullptr) return;
    address = LoopbackBindAddress(uri);
    in_addr a{};
    if (address && inet_pton(AF_INET, address->c_str(), &a) == 1) g_bind_address.store(a.s_addr);
  });
  return address;
}

}  // namespace spingrasp::dds

// Cyclone's (and only Cyclone's: nothing else in these executables binds) bind calls land here.
extern "C" int bind(int fd, const struct sockaddr* address, socklen_t length) {
  const std::uint32_t replacement = spingrasp::dds::g_bind_address.load();
  if (replacement != 0 && address != nullptr && address->sa_family == AF_INET && length >= sizeof(sockaddr_in)) {
    sockaddr_in in{};
    std::memcpy(&in, address, sizeof in);
    int type = 0;
    socklen_t type_length = sizeof type;
    if (in.sin_addr.s_addr == htonl(INADDR_ANY) && getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &type_length) == 0 &&
        type == SOCK_DGRAM) {
      in.sin_addr.s_addr = replacement;
      return static_cast<int>(syscall(SYS_bind, fd, reinterpret_cast<const sockaddr*>(&in), sizeof in));
    }
  }
  return static_cast<int>(syscall(SYS_bind, fd, address, length));
}
