<?xml version="1.0" encoding="UTF-8" ?>
<!-- satsim's default Fast DDS profile (set as FASTRTPS_DEFAULT_PROFILES_FILE by the launcher
     unless the user sets one). Reliable writers heartbeat every 50 ms instead of 3 s, so a
     sample lost on the transport is repaired within tens of milliseconds and the lockstep never
     waits seconds for a retransmission; participants announce themselves quickly at start-up. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="satsim_participant" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <initialAnnouncements>
            <count>10</count>
            <period><sec>0</sec><nanosec>50000000</nanosec></period>
          </initialAnnouncements>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
  <data_writer profile_name="satsim_writer" is_default_profile="true">
    <times>
      <initialHeartbeatDelay><sec>0</sec><nanosec>2000000</nanosec></initialHeartbeatDelay>
      <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
      <nackResponseDelay><sec>0</sec><nanosec>1000000</nanosec></nackResponseDelay>
    </times>
  </data_writer>
  <data_reader profile_name="satsim_reader" is_default_profile="true">
    <times>
      <heartbeatResponseDelay><sec>0</sec><nanosec>1000000</nanosec></heartbeatResponseDelay>
    </times>
  </data_reader>
</profiles>
