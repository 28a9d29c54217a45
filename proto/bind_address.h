// Bound to the configured interface: Cyclone DDS 0.10 binds every receive socket to 0.0.0.0 whatever
// its General/Interfaces list says (ddsi_udp.c: unicast and multicast receive sockets bind to ANY;
// only the transmit socket takes the interface's address), so every process listened on every
// interface of its host. When the configuration (CYCLONEDDS_URI) names exactly one interface, switches
// multicast off and uses UDP over IPv4, the SpinGrasp executables bind those sockets to that
// interface's IPv4 address themselves: this library defines bind(2), which Cyclone's calls resolve
// to, and rewrites an IPv4 UDP bind to INADDR_ANY into one to that address (127.0.0.1 for "lo" on
// deploy/cyclonedds-loopback.xml; the cluster network's address on deploy/cyclonedds-cluster.xml).
//
// Why exactly those conditions: with multicast on, a socket bound to a unicast address no longer
// receives multicast datagrams (Linux delivers them only to sockets bound to ANY or to the group), so
// discovery would go deaf; with several interfaces Cyclone receives on all of them, which one address
// cannot serve; IPv6 and TCP transports bind other families, which this rewrite does not touch. Any
// other configuration is left exactly as Cyclone does it.
#pragma once

#include <optional>
#include <string>

namespace spingrasp::dds {

/// The address that receive sockets bind to for the configuration `cyclonedds_uri` (the value of
/// CYCLONEDDS_URI: comma-separated file://paths and inline XML, ${VAR} and ${VAR:-default} taken
/// from the environment). It is the IPv4 address of the one interface listed (NetworkInterface by
/// name and/or address, or the deprecated NetworkInterfaceAddress, a name or an address), found on
/// this host by getifaddrs (its first IPv4 address when it has several, as Cyclone takes), when
/// exactly one is listed, it does not ask for multicast, AllowMulticast is false and Transport is
/// udp or default. nullopt (Cyclone's ANY) otherwise; also for a file that cannot be read (Cyclone
/// reports it), for NetworkInterfaceAddress "auto", and for an absent interface that says
/// presence_required="false" (Cyclone then picks another).
/// Throws std::runtime_error naming the interface (and the host's interfaces) when the one listed
/// does not exist on this host or has no IPv4 address: Cyclone would fail or bind elsewhere.
std::optional<std::string> BindAddress(const std::string& cyclonedds_uri);

/// The configuration CYCLONEDDS_URI names, or nullopt when it is unset or empty. Cyclone's own
/// default then listens on every interface (0.0.0.0 and the host's external addresses), so
/// dds::Participant creates the domain from kDefaultConfiguration instead: a service is reachable
/// from the network only when a configuration says so.
std::optional<std::string> NamedConfiguration();

/// The embedded default: deploy/cyclonedds-loopback.xml's settings (loopback only, no multicast,
/// participant indices up to 60, 5 s leases), so that unconfigured processes of one host find each other.
extern const char kDefaultConfiguration[];

/// For the executables' --help: how the configuration is named, and what holds without one.
extern const char kConfigurationHelp[];

/// Sets the process's bind policy from the named configuration (else the embedded default), once,
/// before the first participant (dds::Participant calls it). Returns the address in force, if any;
/// throws as BindAddress does (again on every call, so that each participant's creation reports it).
std::optional<std::string> ApplyBindPolicy();

}  // namespace spingrasp::dds
