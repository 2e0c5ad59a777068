<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS profile of the pip set-up: quick, reliable discovery between processes on
     one machine (loopback only; ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST is set too).
     Late joiners were matched only after ~2.5 s with the defaults. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="tss_participant" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <initialAnnouncements>
            <count>10</count>
            <period><sec>0</sec><nanosec>100000000</nanosec></period>
          </initialAnnouncements>
          <leaseAnnouncement><sec>0</sec><nanosec>300000000</nanosec></leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
