// The bind policy (bind_address.h): reading the configuration, finding the interface's address, and
// the bind(2) that Cyclone's calls resolve to (defined here, linked into every executable through
// dds::Participant).
#include "proto/bind_address.h"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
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

std::string Trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r\n") - a + 1);
}

std::string WithoutComments(const std::string& doc) {
  // Comments may mention elements (the shipped files' do).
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
  return xml;
}

// The trimmed text of the last <tag>...</tag> in `xml`, if any.
std::optional<std::string> ElementText(const std::string& xml, const std::string& tag) {
  const std::string open = "<" + tag + ">";
  std::optional<std::string> text;
  for (std::size_t at = xml.find(open); at != std::string::npos; at = xml.find(open, at + 1)) {
    const std::size_t end = xml.find('<', at + open.size());
    if (end == std::string::npos) break;
    text = Trim(xml.substr(at + open.size(), end - at - open.size()));
  }
  return text;
}

// One interface of General/Interfaces: NetworkInterface's name and address attributes, or the
// deprecated NetworkInterfaceAddress's text (which Cyclone matches against names and addresses).
struct ListedInterface {
  std::string name, address, name_or_address;
  bool presence_required = true;
};

std::optional<std::uint32_t> Ipv4(const std::string& text) {
  in_addr a{};
  if (inet_pton(AF_INET, text.c_str(), &a) != 1) return std::nullopt;
  return a.s_addr;
}

// Cyclone matches an address against the interface's own, or against its network when the host part
// is zero ("10.77.0.0" for 10.77.0.1/24).
bool AddressMatches(std::uint32_t wanted, std::uint32_t own, std::uint32_t mask) {
  return wanted == own || (mask != 0 && (wanted & mask) == wanted && (own & mask) == wanted);
}

std::optional<std::string> AddressOf(const ListedInterface& wanted) {
  const std::string& by_address = wanted.name_or_address.empty() ? wanted.address : wanted.name_or_address;
  const std::optional<std::uint32_t> wanted_address = by_address.empty() ? std::nullopt : Ipv4(by_address);
  // An IPv6 address (or anything else that is not IPv4) is Cyclone's to interpret.
  if (!wanted.address.empty() && !wanted_address) return std::nullopt;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) {
    throw std::runtime_error(std::string("cannot list this host's network interfaces (getifaddrs): ") + std::strerror(errno));
  }
  std::vector<std::string> names;  // every interface of the host, for the error
  std::optional<std::string> found;
  bool named_exists = false;
  for (const ifaddrs* i = list; i != nullptr; i = i->ifa_next) {
    const std::string name = i->ifa_name != nullptr ? i->ifa_name : "";
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
    named_exists = named_exists || name == wanted.name || name == wanted.name_or_address;
    if (found || i->ifa_addr == nullptr || i->ifa_addr->sa_family != AF_INET) continue;
    const std::uint32_t own = reinterpret_cast<const sockaddr_in*>(i->ifa_addr)->sin_addr.s_addr;
    const std::uint32_t mask =
        i->ifa_netmask != nullptr ? reinterpret_cast<const sockaddr_in*>(i->ifa_netmask)->sin_addr.s_addr : 0;
    const bool match = wanted.name_or_address.empty()
                           ? (wanted.name.empty() || name == wanted.name) &&
                                 (!wanted_address || AddressMatches(*wanted_address, own, mask))
                           : name == wanted.name_or_address || (wanted_address && AddressMatches(*wanted_address, own, mask));
    if (!match) continue;
    char text[INET_ADDRSTRLEN];
    inet_ntop(AF_INET, &own, text, sizeof text);
    found = text;
  }
  freeifaddrs(list);
  if (found || !wanted.presence_required) return found;
  const std::string name = !wanted.name.empty() ? wanted.name : wanted.name_or_address;
  std::string what, all;
  if (named_exists) {
    what = "'" + name + "', which has no IPv4 address" + (wanted_address ? " " + by_address : std::string()) +
           " on this host";
  } else if (!wanted.name.empty() || !wanted_address) {
    what = "'" + name + "', which does not exist on this host";
  } else {
    what = "with address " + by_address + ", which no interface of this host has";
  }
  for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
  throw std::runtime_error("the DDS configuration (CYCLONEDDS_URI) names network interface " + what +
                           " (its interfaces: " + all +
                           "); deploy/cyclonedds-cluster.xml takes the name from SPINGRASP_DDS_INTERFACE");
}

}  // namespace

std::optional<std::string> BindAddress(const std::string& cyclonedds_uri) {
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
  std::vector<ListedInterface> listed;
  std::optional<bool> allow_multicast;  // later documents refine earlier ones: the last one counts
  std::optional<std::string> transport;
  for (const std::string& doc : documents) {
    const std::string xml = WithoutComments(doc);
    for (std::size_t at = xml.find("<NetworkInterface"); at != std::string::npos;
         at = xml.find("<NetworkInterface", at + 1)) {
      const std::size_t close = xml.find('>', at);
      if (close == std::string::npos) return std::nullopt;
      std::string element = xml.substr(at, close - at);
      ListedInterface entry;
      if (element.rfind("<NetworkInterfaceAddress", 0) == 0) {
        const std::size_t end = xml.find('<', close);
        if (end == std::string::npos) return std::nullopt;
        entry.name_or_address = Trim(xml.substr(close + 1, end - close - 1));
        if (Lower(entry.name_or_address) == "auto") return std::nullopt;
      } else {
        std::replace_if(element.begin(), element.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)); }, ' ');
        entry.name = Attribute(element, "name").value_or("");
        entry.address = Attribute(element, "address").value_or("");
        if (Lower(Attribute(element, "multicast").value_or("")) == "true") return std::nullopt;
        entry.presence_required = Lower(Attribute(element, "presence_required").value_or("true")) != "false";
        if (entry.name.empty() && entry.address.empty()) return std::nullopt;
      }
      listed.push_back(entry);
    }
    if (const auto value = ElementText(xml, "AllowMulticast")) allow_multicast = Lower(*value) != "false";
    if (const auto value = ElementText(xml, "Transport")) transport = Lower(*value);
  }
  if (listed.size() != 1 || !allow_multicast.has_value() || *allow_multicast) return std::nullopt;
  if (transport && *transport != "udp" && *transport != "default") return std::nullopt;
  return AddressOf(listed.front());
}

const char kDefaultConfiguration[] =
    "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
    "<MaxAutoParticipantIndex>60</MaxAutoParticipantIndex><LeaseDuration>5 s</LeaseDuration></Discovery>"
    "</Domain></CycloneDDS>";

const char kConfigurationHelp[] =
    "DDS configuration: CYCLONEDDS_URI names it (several hosts: CYCLONEDDS_URI=file://<install>/deploy/\n"
    "cyclonedds-cluster.xml with SPINGRASP_DDS_INTERFACE, deploy/README.md); unset, the embedded default\n"
    "binds loopback only (127.0.0.1), so only processes of this host are reached.";

std::optional<std::string> NamedConfiguration() {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (uri == nullptr || *uri == '\0') return std::nullopt;
  return std::string(uri);
}

std::optional<std::string> ApplyBindPolicy() {
  static std::once_flag once;
  static std::optional<std::string> address;
  // A throw leaves the flag unset, so the next participant's creation reports the error again.
  std::call_once(once, [] {
    address = BindAddress(NamedConfiguration().value_or(kDefaultConfiguration));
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
