<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS on a cell network: the controller PC, the robot interface (on or beside the robot
  controller) and a remote sensor node, each on its own host, unicast discovery between them and
  no multicast (many plant networks drop it; it also keeps other cells' traffic away).

  Use it on every host of the cell, from the cell YAML:
      link:
        dds_config: file:///etc/cellguard/cell-network.xml
  or with CYCLONEDDS_URI=file:///etc/cellguard/cell-network.xml.

  Edit per cell:
    * Peers: one line per host of the cell (this one included), by address or host name.
    * The interface: the name of this host's cell-network interface. Cyclone expands the
      environment, so one file serves every host: set CELLGUARD_DDS_INTERFACE where the
      interface is not eth0 (`CELLGUARD_DDS_INTERFACE=enp2s0 cellguard run ...`).
    * MaxAutoParticipantIndex: at least the number of DDS processes on the busiest host minus
      one (controller + monitors + tools); discovery probes that many ports on every peer.
  One cell per DDS domain (link.domain_id) when several cells share the network.

  The network tests (tests/net) run the controller, robot interface and sensor node in network
  namespaces with exactly these addresses and this file, so what is shipped here is what is
  tested.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${CELLGUARD_DDS_INTERFACE:-eth0}"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>9</MaxAutoParticipantIndex>
      <!-- Participants announce themselves every second (Cyclone's default: 30 s). A link down
           longer than the participant lease (10 s) drops the peer; it is found again at its next
           announcement, so this interval is the extra downtime after such an outage (measured:
           tests/net, override_partition_10s). Cost: one small packet per second per peer. -->
      <SPDPInterval>1s</SPDPInterval>
      <Peers>
        <Peer address="10.42.0.1"/>  <!-- controller PC: cellguard run -->
        <Peer address="10.42.0.2"/>  <!-- robot controller: cellguard-robot -->
        <Peer address="10.42.0.3"/>  <!-- sensor node: cellguard node (camera / Kinect) -->
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
