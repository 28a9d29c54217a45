<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Cyclone DDS configuration for one host: every participant on the loopback interface, for the
  embedded default (coordinator + local workers), the daemon's local clients and the test suite.
  Use it with CYCLONEDDS_URI=file:///path/to/deploy/cyclonedds-loopback.xml.

  - lo has no multicast: Cyclone would disable it itself (warning on every participant), so
    AllowMulticast=false says so. Discovery is then unicast SPDP to the ports of participant
    indices 0..MaxAutoParticipantIndex on localhost; each process takes one index. The default
    maximum (9) limits a host to 10 DDS processes ("Failed to find a free participant index"),
    too few for a coordinator, workers, a daemon, clients and parallel tests, hence 60.
    (Port of index i in domain d: 7410 + 250 d + 2 i, so domain ids up to 230 stay below 65535.)
  - LeaseDuration: a peer killed with SIGKILL sends no goodbye; the others notice only when its
    participant lease expires (default 10 s). 5 s lets the fault tests (kill -9 a worker) see a
    dead worker's instances go NOT_ALIVE_NO_WRITERS in a few seconds. Not shorter: Cyclone re-sends
    a participant's SPDP at 80% of its lease (here every 4 s), and on this 2-core machine with
    every core running a solver the 1 s margin must absorb scheduling delays, or live peers expire.
  - Bound to 127.0.0.1 only: Cyclone 0.10 binds its receive sockets to 0.0.0.0 whatever
    Interfaces says (only its transmit socket takes the interface's address), so the SpinGrasp
    executables bind them to the address of the one interface listed (lo: 127.0.0.1) themselves for
    a configuration like this one, with one interface and AllowMulticast=false (proto/bind_address.h;
    checked by tests/deploy/deploy_loopback_test.cc, which reads the sockets the processes hold). Other
    programs (ddsperf, cyclonedds-tools) on this file still listen on 0.0.0.0.
  - Domain id="any": the domain id passed to dds_create_participant picks the domain, so parallel
    test runs isolate themselves by using different ids.
-->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <LeaseDuration>5 s</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
