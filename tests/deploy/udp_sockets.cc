// The UDP sockets a process holds (see udp_sockets.h).
#include "tests/deploy/udp_sockets.h"

#include <arpa/inet.h>
#include <dirent.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace spingrasp::deploy_test {

std::vector<std::string> UdpSocketsOf(pid_t pid) {
  const std::string proc = "/proc/" + std::to_string(pid);
  std::map<std::string, std::string> by_inode;  // inode -> local address
  for (const char* table : {"/net/udp", "/net/udp6"}) {
    std::ifstream f(proc + table);
    std::string line;
    std::getline(f, line);  // header
    while (std::getline(f, line)) {
      std::istringstream in(line);
      std::vector<std::string> cols;
      for (std::string c; in >> c;) cols.push_back(c);
      if (cols.size() > 9) by_inode[cols[9]] = cols[1];
    }
  }
  std::vector<std::string> out;
  DIR* d = opendir((proc + "/fd").c_str());
  if (d == nullptr) return out;
  while (const dirent* e = readdir(d)) {
    char target[256];
    const ssize_t n = readlink((proc + "/fd/" + e->d_name).c_str(), target, sizeof target - 1);
    if (n <= 0) continue;
    target[n] = '\0';
    const std::string t = target;
    if (t.rfind("socket:[", 0) != 0) continue;
    const auto found = by_inode.find(t.substr(8, t.size() - 9));
    if (found != by_inode.end()) out.push_back(found->second);
  }
  closedir(d);
  return out;
}

std::string KernelHex(const std::string& ipv4) {
  in_addr a{};
  if (inet_pton(AF_INET, ipv4.c_str(), &a) != 1) throw std::invalid_argument("not an IPv4 address: '" + ipv4 + "'");
  char hex[9];
  std::snprintf(hex, sizeof hex, "%08X", static_cast<unsigned>(a.s_addr));
  return hex;
}

}  // namespace spingrasp::deploy_test
