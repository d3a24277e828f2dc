<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Cyclone DDS (0.10) configuration for ONE HOST: all traffic on 127.0.0.1, no multicast,
  unicast discovery of the local participants. The default of the services with --dds cyclonedds
  (when neither profile nor CYCLONEDDS_URI is given they load the installed copy,
  share/fjm-ailc/cyclonedds/cyclonedds_loopback.xml, or this file in a source tree), and the
  file to use for fjm-monitor on one host:
      CYCLONEDDS_URI=file:///path/to/deploy/cyclonedds_loopback.xml fjm-monitor ...
  Other networks: cyclonedds_multicast.xml, cyclonedds_peers.xml (deploy/docs/deployment.md).
  The Fast DDS participants must then announce a 127.0.0.1 locator: the builtin transports of
  deploy/qos/fjm_fastdds_profiles.xml (default profile) do on one host; its udp_only profile does
  not (Cyclone drops those participants: "no unicast address"); tests/monitor/fastdds_loopback.xml
  does (UDPv4 interfaceWhiteList 127.0.0.1) and also announces itself to us at once.

  How discovery works here: with a Peer without a port, Cyclone sends its participant
  announcement (SPDP) to the unicast discovery port of every participant index
  0..MaxAutoParticipantIndex on that address (port 7400 + 250 * domain + 10 + 2 * index);
  every Fast DDS or Cyclone participant of the host listens on one of them. A participant that
  starts later is found at our next announcement (SPDPInterval: 0.5 s here), or at once if it
  announces itself to us (Fast DDS initialPeersList 127.0.0.1 with a maxInitialPeersRange that
  covers our index). The tracking error is volatile: samples written before the match are not
  delivered (the summaries are transient local and arrive late, but arrive).

  For a real network (monitor and services on different hosts) with multicast, the simplest is
  not to set CYCLONEDDS_URI at all: Cyclone's defaults (multicast discovery on the first
  multicast-capable interface) find the services with either Fast DDS profile. Otherwise copy
  this file and change the Domain below:
    * Interfaces: the interface that reaches the services, e.g.
          <NetworkInterface name="eth0"/>   or   <NetworkInterface address="192.168.1.10"/>
      (or delete Interfaces: Cyclone then picks the first multicast-capable interface);
    * multicast networks: AllowMulticast true (or delete it) and delete Peers / ParticipantIndex /
      MaxAutoParticipantIndex; discovery then uses the standard group 239.255.0.1 as Fast DDS does;
    * networks without multicast (some clouds / container networks): keep AllowMulticast false
      and list one <Peer address="..."/> per host running a service (the Fast DDS side then needs
      an initialPeersList with this host's address).
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>50</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <!-- As the Fast DDS default profile: every participant announces itself every 0.5 s (a
           restarted service is found within one period) and a dead one is dropped after 3 s
           (Cyclone's default 10 s; a dead reader stays matched until then). -->
      <SPDPInterval>0.5s</SPDPInterval>
      <LeaseDuration>3s</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
