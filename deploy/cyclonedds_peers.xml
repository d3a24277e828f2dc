<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Cyclone DDS (0.10) configuration for SEVERAL HOSTS WITHOUT MULTICAST (some clouds and
  container networks): unicast discovery of a fixed list of peers. Copy it, list one <Peer/> per
  host that runs a service or a monitor (this host's own address included: several services of
  one host find each other through it), and use it with
      fjm-plant --dds cyclonedds --profile /path/to/your/cyclonedds_peers.xml ...
  (or CYCLONEDDS_URI=file:///...). The addresses below are placeholders (TEST-NET-1, e.g.
  plant 192.0.2.11, controller .12, memory .13): replace them with your hosts' addresses.
  With a Peer without a port, Cyclone sends its announcement to the unicast discovery port of
  every participant index 0..MaxAutoParticipantIndex of that host (port 7400 + 250 * domain + 10
  + 2 * index): raise MaxAutoParticipantIndex when more participants share a host. A Fast DDS
  service on such a network needs the matching initialPeersList (udp_only profile of
  deploy/qos/fjm_fastdds_profiles.xml).
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="192.0.2.11"/>
        <Peer address="192.0.2.12"/>
        <Peer address="192.0.2.13"/>
      </Peers>
      <SPDPInterval>2s</SPDPInterval>
      <LeaseDuration>10s</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
