<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS (2.9) XML profiles of fjm-ailc.

  Load with the services' flag profile FILE (the transport library calls
  load_XML_profiles_file(FILE) and then load_profiles(); Fast DDS itself ignores the
  is_default_profile entries of a file for the default participant QoS until load_profiles()).

    (default)  participant "fjm_default": the lockstep loop on one host, loopback only: UDPv4
               restricted to 127.0.0.1 (discovery included), so nothing leaves the host.
               No shared-memory transport: a process killed with SIGKILL can leave its peers'
               shared-memory ports unusable (measured here: a memory SIGKILLed mid-run left the
               controller receiving nothing more), and UDP over loopback was as fast as shared
               memory for the lockstep round trip (tests/bench). The transport "fjm_shm" is kept
               below for users who want it (add it to userTransports).
    udp_only   participant "fjm_udp_only": UDPv4 only, for containers / network namespaces where
               /dev/shm is not shared. Uncomment initialPeersList when multicast discovery does
               not cross the network (e.g. some container networks).

  Data-sharing is not a transport: with its default (AUTO) Fast DDS moves bounded samples between
  endpoints of one host through /dev/shm even when the participant has UDPv4 only. It is an
  endpoint QoS, so a participant profile cannot turn it off; fjm_transport does, on every endpoint
  of a participant that has no shared-memory transport (this udp_only profile, or the flag udp-only).

  The code sets the semantics of each topic (reliability, history, durability, liveliness:
  deploy/docs/architecture.md); the default data_writer / data_reader profiles below carry the
  reliability timing: a lost sample of the lockstep is repaired within one heartbeat period
  (Fast DDS default: 3 s) instead of stalling the loop.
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
        <!-- 1 MiB socket buffers (Linux default 208 KiB): with several robots on one domain every
             plant and controller receives every pair's lockstep samples, and a process that is
             not scheduled for ~70 ms overflowed the default buffer (tests/bench/bench_scale.sh:
             ~10^5 UDP receive-buffer drops at the plants with 4 pairs, each one a repair and a
             stall; 8 pairs never finished an iteration). With 1 MiB: no drop with 8 pairs.
             Linux caps the request at net.core.rmem_max / wmem_max. -->
        <sendBufferSize>1048576</sendBufferSize>
        <receiveBufferSize>1048576</receiveBufferSize>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>fjm_udpv4</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>1048576</sendBufferSize>
        <receiveBufferSize>1048576</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="fjm_default" is_default_profile="true">
      <rtps>
        <name>fjm_default</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>fjm_udpv4_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <!-- A dead process is dropped after 3 s (Fast DDS default 20 s) and every participant
                 announces itself every 0.5 s (default 3 s): a restarted service reuses the dead
                 one's ports and is discovered within one announcement period (with 2 s: 1.5-1.9 s
                 of every restart), and a dead reader stays matched for at most 3 s (6 missed
                 announcements; a process stopped or starved longer is dropped and found again
                 when it announces itself). Measured costs: deploy/docs/services.md ("Faults"). The
                 plant detects a dead controller sooner through writer liveliness (1 s) and its
                 command timeout. -->
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>500000000</nanosec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <participant profile_name="udp_only">
      <rtps>
        <name>fjm_udp_only</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>fjm_udpv4</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <!-- several hosts: the longer lease rides out a network hiccup (deploy/docs/deployment.md 7) -->
            <leaseDuration>
              <sec>10</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>2</sec>
            </leaseAnnouncement>
          </discovery_config>
          <!-- Initial peers (unicast discovery), e.g. for compose services "plant", "controller"
               and "memory" on a network without multicast. Fast DDS then does not announce to the
               default multicast group; list every peer (an IP address, or a host name).
          <initialPeersList>
            <locator>
              <udpv4>
                <address>172.20.0.11</address>
              </udpv4>
            </locator>
            <locator>
              <udpv4>
                <address>172.20.0.12</address>
              </udpv4>
            </locator>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
          -->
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
