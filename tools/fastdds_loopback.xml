<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS profile of the pip set-up: every DDS socket on loopback, discovery by
     unicast to the local ports only, and quick, reliable discovery between processes on
     one machine.
     - transport: UDPv4 restricted to 127.0.0.1 (interface allowlist, Fast DDS 2.x
       spelling interfaceWhiteList) plus shared memory; the builtin transports are off,
       so nothing binds to 0.0.0.0 or to an external interface;
     - no multicast locator at all: initial peers are the local participants' unicast
       ports (127.0.0.1, participant ids 0..31: maxInitialPeersRange);
     - the environment sets ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT so that the rmw
       leaves this profile alone: with LOCALHOST, rmw_fastrtps_cpp 8.4 adds a transport
       of its own that binds 0.0.0.0 and the external interface;
     - late joiners were matched only after ~2.5 s with the defaults, hence the
       announcements;
     - a reliable writer announces what it has sent every 0.1 s (heartbeat; the default
       is 3 s): a sample lost on a loaded machine is repaired only after the next
       heartbeat, and a reliable reader delivers nothing behind the gap until then, which
       with the default outlasted the dynamics node's 2 s command timeout
       (tests/test_faults.py::test_a_plan_slower_than_the_command_timeout_still_flies
       failed in 3 of 28 runs beside two busy loops, always at t = 160 s with every
       command recorded by the recorder).
     tests/test_faults.py checks the sockets a running mission binds. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>tss_udp_loopback</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
      <maxInitialPeersRange>32</maxInitialPeersRange>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>tss_shm</transport_id>
      <type>SHM</type>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="tss_participant" is_default_profile="true">
    <rtps>
      <useBuiltinTransports>false</useBuiltinTransports>
      <userTransports>
        <transport_id>tss_shm</transport_id>
        <transport_id>tss_udp_loopback</transport_id>
      </userTransports>
      <builtin>
        <metatrafficUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </metatrafficUnicastLocatorList>
        <initialPeersList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </initialPeersList>
        <discovery_config>
          <initialAnnouncements>
            <count>10</count>
            <period><sec>0</sec><nanosec>100000000</nanosec></period>
          </initialAnnouncements>
          <leaseAnnouncement><sec>0</sec><nanosec>300000000</nanosec></leaseAnnouncement>
        </discovery_config>
      </builtin>
      <defaultUnicastLocatorList>
        <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
      </defaultUnicastLocatorList>
    </rtps>
  </participant>
  <data_writer profile_name="tss_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
