<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS (2.9) profile of the monitor test: the services of deploy/qos/fjm_fastdds_profiles.xml
  (same lease, heartbeat and NACK timing), but reachable over UDP on 127.0.0.1 by a Cyclone DDS
  participant configured with deploy/cyclonedds_loopback.xml (no multicast).

  What differs from the default profile, and why (measured with Fast DDS 2.9.1, Cyclone 0.10.2):
    * transport UDPv4 only (as the default profile; no shared memory, which a SIGKILLed peer can
      leave unusable), restricted to 127.0.0.1 (interfaceWhiteList) so that Fast DDS announces
      loopback locators. With a UDPv4 user transport without it, Cyclone on 127.0.0.1
      finds no usable unicast locator in the announcement and drops the participant ("no
      unicast address" in its discovery trace); so it does with the default file's udp_only;
    * initialPeersList 127.0.0.1 with maxInitialPeersRange 10 on that transport: each Fast DDS
      participant announces itself at once to the discovery ports of participant indexes 0..9
      on 127.0.0.1, where a Cyclone participant started earlier listens (it takes the lowest
      free index). Without it a Fast DDS participant announces itself to multicast only, and
      Cyclone (no multicast) finds it only at its own next announcement (SPDPInterval, 1 s in
      deploy/cyclonedds_loopback.xml): a controller writes its first tracking samples before
      the monitor is matched. A larger range costs start-up time with the SHM transport
      (participant + endpoints: about 0.9 s with 51, 0.1 s with 10).
    Note: initial peers replace the multicast announcements, so this is a one-host profile.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>

    <transport_descriptors>
      <transport_descriptor>
        <transport_id>fjm_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>fjm_udpv4_loopback</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>1048576</sendBufferSize>
        <receiveBufferSize>1048576</receiveBufferSize>
        <maxInitialPeersRange>10</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="fjm_loopback" is_default_profile="true">
      <rtps>
        <name>fjm_loopback</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>fjm_udpv4_loopback</transport_id>
        </userTransports>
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
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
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
