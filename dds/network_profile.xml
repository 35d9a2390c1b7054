<?xml version="1.0" encoding="UTF-8" ?>
<!-- A Fast DDS profile for a run spread over several hosts (docs/multi-host.md). Copy it to
     each host and edit two things there:
       1. 192.0.2.1, the address of THIS host's interface on the rig's network (it appears
          twice: the interface whitelist and the metatraffic locator);
       2. the initial peers: one <locator> per host of the rig (this one included).
     192.0.2.0/24 is TEST-NET-1 (RFC 5737): never routed, so this file sends nothing anywhere
     until you edit it. DDS traffic uses only the whitelisted interface (no builtin transports,
     no multicast): discovery is by unicast to the peers. Pass it with `hil node ... --profile
     FILE` and `hil fly ... --profile FILE`. Domain d uses UDP ports 7400 + 250 d and up:
     open them between the hosts. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>hil_udp_network</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>192.0.2.1</address>
        </interfaceWhiteList>
        <!-- The participants per host a peer probes for (participant ids 0-31). -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="hil_network" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>hil_udp_network</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>192.0.2.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>192.0.2.1</address>
              </udpv4>
            </locator>
            <locator>
              <udpv4>
                <address>192.0.2.2</address>
              </udpv4>
            </locator>
            <locator>
              <udpv4>
                <address>192.0.2.3</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
