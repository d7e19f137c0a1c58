<?xml version="1.0" encoding="UTF-8" ?>
<!-- clasp default: shared memory plus UDP on 127.0.0.1 only. No multicast leaves the host: a
     unicast metatraffic locator stops Fast DDS adding its default multicast locators, initial peers
     are 127.0.0.1 (participant ids 0..31), and the built-in transports are off. The same settings
     are built in code when no profile is given (idl/participant.cpp). Select with
     clasp-server --profile deploy/fastdds/loopback.xml, or CLASP_DDS_PROFILE=... -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>clasp_shm</transport_id>
        <type>SHM</type>
        <segment_size>8388608</segment_size> <!-- 8 MiB: 1 MiB samples need >= 2 MiB -->
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>clasp_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="clasp_participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>clasp_shm</transport_id>
          <transport_id>clasp_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
