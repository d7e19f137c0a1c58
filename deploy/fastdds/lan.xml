<?xml version="1.0" encoding="UTF-8" ?>
<!-- OPT-IN, NEVER A DEFAULT. clasp across machines of one LAN without multicast: UDPv4 on the
     interface you name, discovery by unicast to the peers you list. Edit the two marked places
     (your interface address, and every peer daemon/client host), then run with
       clasp-server --profile deploy/fastdds/lan.xml   and   clasp --profile deploy/fastdds/lan.xml ...
     Nothing here multicasts: metatraffic is unicast on the whitelisted interface. The built-in
     transports stay off (clasp refuses profiles that enable them). Not usable in the project
     sandbox, whose only permitted network is 127.0.0.0/8; the loopback addresses below keep the file
     loadable there (tests parse it) and must be replaced for real use. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>clasp_shm</transport_id>
        <type>SHM</type>
        <segment_size>8388608</segment_size>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>clasp_udp_lan</transport_id>
        <type>UDPv4</type>
        <!-- EDIT 1: this host's LAN address -->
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
          <transport_id>clasp_udp_lan</transport_id>
        </userTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <!-- EDIT 1 again: this host's LAN address -->
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <!-- EDIT 2: one locator per peer host (daemons and clients), e.g. 10.0.0.12 -->
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
