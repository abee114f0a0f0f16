<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS profile for a lossy link between the robot and the PC (README, section "Two hosts").
  Use it on both hosts: export FASTDDS_DEFAULT_PROFILES_FILE=$PWD/config/fastdds_lossy_link.xml

  Fast DDS repairs a lost RELIABLE sample only after the writer's next heartbeat, every 3 s by
  default; a lockstep loop waits for every sample, so each lost frame stalls it (the plant re-sends
  the sample after node.resend_period, and the bag records the re-sent copy too). Heartbeats every
  20 ms and immediate ACKNACK/repair answers bring a lost sample back within a few tens of ms
  (measured across network namespaces with 10 % frame loss: no re-send, no sample lost or duplicated).
  Only the timing of the reliability protocol changes; the QoS of the topic contract stays as it is.
  The hopper nodes use the same timings by default (src/hopper_msgs/hopper_msgs/ros/fastdds_profile.xml)
  unless FASTDDS_DEFAULT_PROFILES_FILE is set; set this file to give them to other processes too.
-->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <data_writer profile_name="hopper_lossy_link_writer" is_default_profile="true">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>20000000</nanosec></heartbeat_period>
        <nack_response_delay><sec>0</sec><nanosec>0</nanosec></nack_response_delay>
      </times>
    </data_writer>
    <data_reader profile_name="hopper_lossy_link_reader" is_default_profile="true">
      <times>
        <heartbeat_response_delay><sec>0</sec><nanosec>0</nanosec></heartbeat_response_delay>
      </times>
    </data_reader>
  </profiles>
</dds>
