<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS (2.9) profile of tests/netns/run_netns_test.sh: discovery through initial peers only,
  no multicast at all. Load it with "profile FILE" (and "profile-name fjm_initial_peers",
  also the file's default participant profile).

  The peers are the three namespace addresses of the test, plant 10.231.0.1, controller
  10.231.0.2, memory 10.231.0.3; the test replaces the third byte ("0") with the one it chose
  from its pid (sed 's/10\.231\.0\./10.231.X./'), so this file also works as it is for X = 0.

  What keeps everything unicast:
    initialPeersList           the participant announces itself (SPDP) to these addresses only,
                               not to the default multicast group 239.255.0.1. A locator without
                               a port stands for the metatraffic unicast ports of participant ids
                               0 .. maxInitialPeersRange-1 (default 4) of the domain on that host:
                               7400 + 250 * domain + 10 + 2 * id.
    metatrafficUnicastLocatorList
                               a listening locator for discovery given explicitly: then Fast DDS
                               adds no default metatraffic locators, so it neither joins nor
                               listens on the multicast group. Address 0.0.0.0 and no port: all
                               interfaces, the well-known port of the participant id (measured
                               with ss: only 7410 / 7411 + 250 * domain + 2 * id are bound, and
                               no multicast group is joined).
    defaultUnicastLocatorList  the same for user data (port 7400 + 250 * domain + 11 + 2 * id).
    defaultMulticastLocatorList
                               empty (the Fast DDS default): no user data by multicast.

  Everything else as the "udp_only" profile of deploy/qos/fjm_fastdds_profiles.xml: UDPv4 only
  (no shared memory, so the services also turn data-sharing off), lease 10 s / announcement 2 s,
  and the default writer / reader timing of that file (this file replaces it, it is not loaded
  with it).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>

    <transport_descriptors>
      <transport_descriptor>
        <transport_id>fjm_udpv4</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>1048576</sendBufferSize>
        <receiveBufferSize>1048576</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="fjm_initial_peers" is_default_profile="true">
      <rtps>
        <name>fjm_initial_peers</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>fjm_udpv4</transport_id>
        </userTransports>
        <defaultUnicastLocatorList>
          <locator>
            <udpv4>
              <address>0.0.0.0</address>
            </udpv4>
          </locator>
        </defaultUnicastLocatorList>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>10</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>2</sec>
            </leaseAnnouncement>
          </discovery_config>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>10.231.0.1</address>
              </udpv4>
            </locator>
            <locator>
              <udpv4>
                <address>10.231.0.2</address>
              </udpv4>
            </locator>
            <locator>
              <udpv4>
                <address>10.231.0.3</address>
              </udpv4>
            </locator>
          </initialPeersList>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>0.0.0.0</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>

    <data_writer profile_name="fjm_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeatPeriod>
        <nackResponseDelay>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </nackResponseDelay>
      </times>
    </data_writer>

    <data_reader profile_name="fjm_reader" is_default_profile="true">
      <times>
        <heartbeatResponseDelay>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </heartbeatResponseDelay>
      </times>
    </data_reader>

  </profiles>
</dds>
