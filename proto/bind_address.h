// Loopback that is loopback: Cyclone DDS 0.10 binds every receive socket to 0.0.0.0 whatever its
// General/Interfaces list says (ddsi_udp.c: unicast and multicast receive sockets bind to ANY; only
// the transmit socket takes the interface's address), so a process on the loopback configuration
// listened on every interface. When the configuration (CYCLONEDDS_URI) lists only loopback interfaces
// and switches multicast off, as deploy/cyclonedds-loopback.xml does, the SpinGrasp executables bind
// those sockets to 127.0.0.1 themselves: this library defines bind(2), which Cyclone's calls resolve
// to, and rewrites an IPv4 UDP bind to INADDR_ANY into one to 127.0.0.1. Any other configuration
// (a cluster interface, multicast, several interfaces) is left exactly as Cyclone does it.
#pragma once

#include <optional>
#include <string>

namespace spingrasp::dds {

/// The address that receive sockets bind to for the configuration `cyclonedds_uri` (the value of
/// CYCLONEDDS_URI: comma-separated file://paths and inline XML, ${VAR} and ${VAR:-default} taken
/// from the environment): "127.0.0.1" when every NetworkInterface it lists (or the deprecated
/// NetworkInterfaceAddress) is loopback ("lo", "localhost", 127.x.y.z), at least one is listed, none
/// asks for multicast, and AllowMulticast is false; nullopt (Cyclone's ANY) otherwise. A file that
/// cannot be read gives nullopt (Cyclone reports it).
std::optional<std::string> LoopbackBindAddress(const std::string& cyclonedds_uri);

/// Sets the process's bind policy from CYCLONEDDS_URI, once, before the first participant
/// (dds::Participant calls it). Returns the address in force, if any.
std::optional<std::string> ApplyBindPolicy();

}  // namespace spingrasp::dds
