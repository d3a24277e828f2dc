<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Cyclone DDS (0.10) configuration of fjm-monitor for ONE HOST: all traffic on 127.0.0.1,
  no multicast, unicast discovery of the local participants. Use it with
      CYCLONEDDS_URI=file:///path/to/deploy/cyclonedds_loopback.xml fjm-monitor ...
  The Fast DDS participants must then announce a 127.0.0.1 locator: the builtin transports of
  deploy/qos/fjm_fastdds_profiles.xml (default profile) do on one host; its udp_only profile does
  not (Cyclone drops those participants: "no unicast address"); tests/monitor/fastdds_loopback.xml
  does (UDPv4 interfaceWhiteList 127.0.0.1) and also announces itself to us at once.

  How discovery works here: with a Peer without a port, Cyclone sends its participant
  announcement (SPDP) to the unicast discovery port of every participant index
  0..MaxAutoParticipantIndex on that address (port 7400 + 250 * domain + 10 + 2 * index);
  every Fast DDS or Cyclone participant of the host listens on one of them. A participant that
  starts later is found at our next announcement (SPDPInterval: 1 s here), or at once if it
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
      <!-- re-announce every second so that participants started after us find us quickly -->
      <SPDPInterval>1s</SPDPInterval>
    </Discovery>
  </Domain>
</CycloneDDS>
