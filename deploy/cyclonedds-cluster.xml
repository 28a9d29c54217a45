<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Cyclone DDS configuration for a cluster network without multicast (typical of HPC and cloud
  networks): unicast discovery to listed peers. Use on every host:

    export SPINGRASP_DDS_INTERFACE=eth0                 # the cluster network's interface (default eth0)
    export SPINGRASP_DDS_PEER_COORDINATOR=10.0.0.1      # the coordinator's host: its address on that interface
                                                        # (or a name resolving to it on every host; not localhost)
    export SPINGRASP_DDS_PEER_DAEMON=10.0.0.1           # the planning daemon's host (default: the coordinator's)
    export CYCLONEDDS_URI=file:///path/to/deploy/cyclonedds-cluster.xml
    # secured: CYCLONEDDS_URI=file:///path/to/deploy/cyclonedds-cluster.xml,file:///path/to/deploy/cyclonedds-secure.xml

  Why these settings:
  - AllowMulticast=false and Peers: SPDP (participant discovery) goes by unicast to the listed
    hosts. Every worker only needs the coordinator's host, every client only the daemon's: a
    participant that receives an SPDP message answers the sender directly, and workers never talk to
    each other. List more hosts with more <Peer/> lines (or let deploy/spingrasp.slurm write them).
  - ParticipantIndex auto: each process on a host takes the next free index i and its unicast
    discovery port 7410 + 250 d + 10 + 2 i (domain d); peers probe indices 0..MaxAutoParticipantIndex
    on every listed host. 80 covers one worker per core on a 64-core node plus the coordinator, the
    daemon, clients and spingrasp-status on the same host; each index costs one SPDP packet per
    peer per period, and 2 * 80 + 11 < 250 keeps domains apart (domain ids 0..230).
  - LeaseDuration 10 s (Cyclone's default, said explicitly): a host that crashes or is cut off is
    noticed by the coordinator after 10 s (its tasks then go back to pending; the coordinator's task
    lease catches the rest). Shorter leases expire live peers on loaded nodes.
  - Bound to the interface: Cyclone 0.10 binds its receive sockets to 0.0.0.0 whatever Interfaces
    says; for this file (one interface, no multicast) the SpinGrasp executables bind them to the
    IPv4 address of SPINGRASP_DDS_INTERFACE themselves (proto/bind_address.h; tested in network
    namespaces by tests/deploy/deploy_bind_test.cc). Hence the peers above must be addresses on the
    cluster interface (or names resolving to them): localhost, the default, reaches nothing. An
    interface that does not exist or has no IPv4 address stops each process with an error naming it.
  - Domain id="any": the domain id comes from the executables' dash-dash-domain option.
-->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${SPINGRASP_DDS_INTERFACE:-eth0}"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>80</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="${SPINGRASP_DDS_PEER_COORDINATOR:-localhost}"/>
        <Peer address="${SPINGRASP_DDS_PEER_DAEMON:-${SPINGRASP_DDS_PEER_COORDINATOR:-localhost}}"/>
      </Peers>
      <LeaseDuration>${SPINGRASP_DDS_LEASE:-10 s}</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
