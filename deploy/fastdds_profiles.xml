<?xml version="1.0" encoding="UTF-8" ?>
<!--
  aquapath's Fast DDS 2.9 profiles (docs/dds.md, "QoS"). deploy/run.sh hands this file to every
  process as FASTRTPS_DEFAULT_PROFILES_FILE unless that is already set or given with
  run.sh option "profiles FILE". Every participant, data writer and data reader starts from the default
  profiles below (is_default_profile="true"); dds/participant.cpp then sets only what the system
  needs, which no profile can change:
    - the partitions (they isolate a run);
    - reliability RELIABLE, history KEEP_ALL, unlimited resource limits, durability
      TRANSIENT_LOCAL, the publication mode (synchronous for steps, replies, frames and hellos,
      asynchronous for orders and results), dynamic payload memory, no data sharing
      (the lock-step protocol depends on them);
    - the participant's name, its transport and discovery peers (run.sh's options interface, peers,
      discovery-server and hosts), and DDS Security in a secure run.
  A participant profile that brings its own <userTransports> keeps them, as long as no
  interface (run.sh option, AQUAPATH_INTERFACE) is given. Change a value here (a copy, given to run.sh's option profiles)
  to tune a deployment; ctest -R 'Profiles|system.hosts' shows a changed value reaching the participants.
  The values below are Fast DDS 2.9's own defaults, written out, except the socket buffers (4 MiB
  instead of the system's 208 KiB: README, "1 000 sensors distributed").
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- Every participant of a run (channel emulator, planner, robot, node processes). -->
    <participant profile_name="aquapath_participant" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <!-- A participant that has not announced itself for this long is dropped; its
                 endpoints unmatch. A node that dies is found sooner by the emulator's
                 step timeout (aquapath-channel option step-timeout). -->
            <leaseDuration><sec>20</sec></leaseDuration>
            <!-- How often a participant announces itself. The emulator's claim window
                 (default 3.5 s) must be longer than this, so that it sees another emulator. -->
            <leaseAnnouncement><sec>3</sec></leaseAnnouncement>
          </discovery_config>
          <!-- User data (not discovery) over unicast only, as on loopback. -->
          <avoid_builtin_multicast>true</avoid_builtin_multicast>
        </builtin>
        <!-- The UDP socket buffers (bytes; 0: the system's default, net.core.rmem_default /
             wmem_default, 208 KiB on Debian 12; Linux caps a request at net.core.rmem_max /
             wmem_max). With 1 000 sensors a window releases ~2 000 samples at once and discovery
             floods every participant: at 208 KiB the receive buffers overflow and drop datagrams
             (/proc/net/snmp Udp RcvbufErrors), a participant's announcements among them, until its
             lease expires at the discovery server and every endpoint of it unmatches. -->
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
      </rtps>
    </participant>
    <!-- Every data writer. -->
    <data_writer profile_name="aquapath_writer" is_default_profile="true">
      <times>
        <!-- A reliable writer's heartbeat: how soon a reader learns of a sample it lost. -->
        <heartbeatPeriod><sec>3</sec></heartbeatPeriod>
        <!-- How long a writer waits before it resends what a reader asked for. -->
        <nackResponseDelay><sec>0</sec><nanosec>5000000</nanosec></nackResponseDelay>
      </times>
    </data_writer>
    <!-- Every data reader. -->
    <data_reader profile_name="aquapath_reader" is_default_profile="true">
      <times>
        <!-- How long a reader waits before it answers a heartbeat (asks for what it lost). -->
        <heartbeatResponseDelay><sec>0</sec><nanosec>5000000</nanosec></heartbeatResponseDelay>
      </times>
    </data_reader>
  </profiles>
</dds>
