<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Cyclone DDS (0.10) configuration for SEVERAL HOSTS ON A MULTICAST NETWORK (a LAN, compose's
  default bridge network): discovery on the standard group 239.255.0.1, as Fast DDS does, so
  services of both vendors find each other. Use it with
      fjm-plant --dds cyclonedds --profile /path/to/deploy/cyclonedds_multicast.xml ...
  (or CYCLONEDDS_URI=file:///path/to/deploy/cyclonedds_multicast.xml).
  Interfaces: Cyclone picks the first multicast-capable interface; name the one that reaches the
  other hosts when there are several, e.g. <NetworkInterface name="eth0"/>.
  Timing as the Fast DDS udp_only profile: announce every 2 s, a dead participant dropped after
  10 s (a network hiccup of a few seconds does not drop a live service).
  The traffic leaves the host: turn DDS-Security on (deploy/docs/security.md; with
  Fast DDS today) on any network that is not yours alone.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface autodetermine="true" multicast="true"/>
      </Interfaces>
      <AllowMulticast>true</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <SPDPInterval>2s</SPDPInterval>
      <LeaseDuration>10s</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
