<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Cyclone DDS (0.10) configuration for ONE HOST with SHARED MEMORY (iceoryx) for the per-tick
  pair: cyclonedds_loopback.xml plus <SharedMemory>. Opt-in and experimental (deploy/docs/deployment.md
  section 11): every service of the cell must use it (--dds cyclonedds --profile this file, or
  CYCLONEDDS_URI=file://...), and iceoryx's daemon must run on the host BEFORE they start:
      apt-get install iceoryx        # iox-roudi (Debian's libddsc is built with iceoryx)
      iox-roudi &                    # one per host: it owns /dev/shm/iceoryx_mgmt, /dev/shm/root
                                     # and the socket /tmp/roudi; containers share them (ipc: host)
  Without a running RouDi a participant does not start (iceoryx waits for it, then gives up).

  What goes over shared memory: fjm/plant_state and fjm/control_command only (the writers of
  every other topic are kept on the network by fjm_transport_cyclone: iceoryx's subscriber queue
  holds 256 samples and drops the oldest of a longer burst whatever the reliability, which lost
  rows of a re-sent trace in a trial run). In lockstep at most one sample of each of the two is
  outstanding, so none is dropped. Readers on other hosts or of the other vendor still get the
  two topics over UDP.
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
      <SPDPInterval>0.5s</SPDPInterval>
      <LeaseDuration>3s</LeaseDuration>
    </Discovery>
    <SharedMemory>
      <Enable>true</Enable>
      <LogLevel>warn</LogLevel>
    </SharedMemory>
  </Domain>
</CycloneDDS>
