#!/usr/bin/env bash
# Prints the XML profile of a Fast DDS discovery server for the system tests: UDPv4 on ADDRESS
# only (no shared-memory transport, so nothing is left in /dev/shm when the test kills it),
# listening on PORT. Start it with `fast-discovery-server -x server@FILE`.
#   tests/system/server_xml.sh ADDRESS PORT > FILE
set -euo pipefail
address="${1:?usage: server_xml.sh ADDRESS PORT}" port="${2:?usage: server_xml.sh ADDRESS PORT}"
cat <<XML
<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>server_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>$address</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="server">
      <rtps>
        <prefix>44.53.00.5f.45.50.52.4f.53.49.4d.41</prefix>
        <builtin>
          <discovery_config><discoveryProtocol>SERVER</discoveryProtocol></discovery_config>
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
