#!/usr/bin/env bash
# Prints the XML profile of aquapath's Fast DDS discovery server (profile
# "aquapath_discovery_server"), listening on ADDRESS:PORT. deploy/run.sh starts its server with it
# (fast-discovery-server -x aquapath_discovery_server@FILE), and so do the system tests that start
# one of their own.
#   deploy/discovery_server_xml.sh ADDRESS PORT > FILE
# UDPv4 on that address only: no shared-memory transport (nothing left in /dev/shm). Its period
# (clientAnnouncementPeriod: how often the server's routine relays what it learned) is 50 ms
# instead of 450 ms: with the clients' 100 ms (dds/participant.cpp), a second emulator of the run
# is refused after ~0.27 s instead of ~0.95 s (load 12), so run.sh's claim window is 0.75 s.
set -euo pipefail
address="${1:?usage: discovery_server_xml.sh ADDRESS PORT}" port="${2:?usage: discovery_server_xml.sh ADDRESS PORT}"
cat <<XML
<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>server_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>$address</address></interfaceWhiteList>
        <!-- Every client's discovery goes through these sockets: 4 MiB, as the clients' (fastdds_profiles.xml). -->
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="aquapath_discovery_server">
      <rtps>
        <prefix>44.53.00.5f.45.50.52.4f.53.49.4d.41</prefix>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
            <clientAnnouncementPeriod><sec>0</sec><nanosec>50000000</nanosec></clientAnnouncementPeriod>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>$address</address><port>$port</port></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
        <userTransports><transport_id>server_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
XML
