<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS timings every hopper node uses unless FASTDDS_DEFAULT_PROFILES_FILE names another profile
  (hopper_msgs.ros.delivery.use_prompt_repairs, before rclpy.init). Only the timing of the reliability
  protocol changes; the QoS of the topic contract stays as it is (the same timings as
  config/fastdds_lossy_link.xml).

  A RELIABLE writer repairs what a reader missed when the reader asks, in answer to a heartbeat: every 3 s
  by default. A reader that was starved of CPU for a moment (a loaded machine) lost what the transport could
  not take meanwhile and, as a RELIABLE reader delivers in order, holds every later sample back until then:
  measured here (a subscriber stopped 0.8 s at 250 Hz) 0.3-3.1 s to catch up with the default, 0.2-0.3 s
  with a heartbeat every 20 ms. The writers' histories (hopper_msgs.contract.WRITER_DEPTH) keep the samples
  meanwhile; these timings make the repair prompt.
-->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <data_writer profile_name="hopper_writer" is_default_profile="true">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>20000000</nanosec></heartbeat_period>
        <nack_response_delay><sec>0</sec><nanosec>0</nanosec></nack_response_delay>
      </times>
    </data_writer>
    <data_reader profile_name="hopper_reader" is_default_profile="true">
      <times>
        <heartbeat_response_delay><sec>0</sec><nanosec>0</nanosec></heartbeat_response_delay>
      </times>
    </data_reader>
  </profiles>
</dds>
