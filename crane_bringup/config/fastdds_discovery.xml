<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS participant defaults for this workspace's localhost stacks (./crane exports
  FASTRTPS_DEFAULT_PROFILES_FILE to this file unless it is set already; rmw_fastrtps builds every participant
  on the default profile and then applies ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST on top, so traffic stays on
  loopback as before).

  Why: a stack starts 5-7 processes at once. A participant's first announcements can go out before the others
  listen, and Fast DDS's default announcement period is 3 s, so a scenario run waited 3.3-3.7 s for the
  simulator's joint_states although every node was up after ~1 s (docs/performance.md). Announcing every 0.5 s,
  and ten times at 0.1 s after start, cut that to 0.7-0.9 s. Only discovery timing changes: no QoS, transport
  or lease duration.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="crane_localhost_discovery" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          <initialAnnouncements>
            <count>10</count>
            <period><sec>0</sec><nanosec>100000000</nanosec></period>
          </initialAnnouncements>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
