<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS participant profile for processes with reliable readers that may be killed and
  started again, a recorder say (docs/design.md §8): each participant announces a lease of 5 s
  instead of Fast DDS's 20 s, so its peers drop a SIGKILLed process 5 s after its last
  announcement. Until then a dead reliable reader holds each writer it read: the writer keeps
  every message for it, a new reliable reader of that writer waits for them to go (5-9.6 s
  measured), and the writer's publish blocks once when they go. The plant and controller do not
  need it (their control inputs are best effort on a wall clock). Use it with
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
