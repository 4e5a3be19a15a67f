<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS participant profile for nodes that may be killed and started again
  (docs/design.md §8): each participant announces a lease of 5 s instead of Fast DDS's 20 s,
  so its peers drop a SIGKILLed process 5 s after its last announcement. With the 20 s lease a
  restarted plant was heard 19.9-30.3 s after it started in 5 of 25 restarts; with this one
  within 9.9 s in all 25. Use it with
      export FASTRTPS_DEFAULT_PROFILES_FILE=$PWD/config/fastdds.xml
  Only the lease and its announcement period change; QoS stay those the nodes ask for.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="pm_joint_ros_short_lease" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <leaseDuration><sec>5</sec></leaseDuration>
          <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
