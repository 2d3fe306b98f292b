<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS profile the project's own launchers start nodes with (excavator_bringup.dds_profile:
  dig_cycle, the benchmarks, soaks and tests through processes.ros_env(), scripts/env.sh and
  dig_cycle.launch.py), each time only when FASTRTPS_DEFAULT_PROFILES_FILE is not set already.
  Fast DDS 2.14 (the Jazzy one) reads only FASTRTPS_DEFAULT_PROFILES_FILE, not FASTDDS_....
  The nodes never set it themselves: a plain `ros2 run` keeps the user's DDS configuration.

  Why (issue #14: a node answers its first input within 2 s of its start): a participant
  announces itself every leaseAnnouncement (3 s by default) after a short burst at its start,
  and a new participant that misses the burst is matched at the next announcement. Measured on
  this 2-core machine, a new subscriber process against a running publisher, 8 trials each:
  default 3 s: matched after 0.000-2.16 s (bimodal: 3 of 8 above 1.3 s; 0.002-2.4 s in earlier
  trials); 1 s: up to 0.95 s; 0.5 s: up to 0.60 s; 0.25 s: up to 0.21 s (every trial of the
  earlier series within 0.27 s). scripts/benchmark_stack.py, start -> first answer of
  dynamics_node: 6.01 s and 2.97 s with the default, 0.98 s twice with this file (0.83-0.85 s of
  it construction); every node of the stack within 1.31 s (README, Benchmarks).

  What it costs: one small discovery datagram per 0.25 s to each known participant (and to the
  localhost initial peers) instead of one per 3 s, and the same to parse at each receiver. Idle
  dynamics_node (nothing to answer), four of them running, /proc/<pid>/stat over 25 s, twice:
  0.25-0.27 % of one core without this file, 0.51-0.53 % with it (1 s: 0.31 %, 0.5 s: 0.38 %).
  The extra grows with the number of participants on the domain.

  leaseDuration stays at its default, 20 s, written here so that the pair is read together: a
  participant that stops announcing (a crashed process) is still dropped after 20 s, now 80
  announcement periods instead of 6.7, so a few late or lost datagrams do not drop a live one.

  Nothing else changes: transports, ports, QoS and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST,
  which the rmw applies on top of this profile (checked: nothing leaves the network card, nodes
  of another ROS_DOMAIN_ID are never seen).
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="excavator_discovery" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <leaseDuration><sec>20</sec><nanosec>0</nanosec></leaseDuration>
          <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
