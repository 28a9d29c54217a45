// The UDP sockets a process holds, as `ss -lunp` shows them, read from /proc: its socket inodes
// (/proc/<pid>/fd) looked up in the UDP tables of its own network namespace (/proc/<pid>/net/udp and
// udp6), so it works for a process inside a namespace made by netns_lab as for one outside.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace spingrasp::deploy_test {

// Local "address:port" of each IPv4 and IPv6 UDP socket of `pid`, in the kernel's hex ("0100007F:1CF2");
// empty when the process is gone.
std::vector<std::string> UdpSocketsOf(pid_t pid);

// The kernel's hex of an IPv4 address in those tables ("127.0.0.1" -> "0100007F"): the address in
// network order printed as a native 32-bit number. Throws std::invalid_argument for a non-IPv4 text.
std::string KernelHex(const std::string& ipv4);

}  // namespace spingrasp::deploy_test
