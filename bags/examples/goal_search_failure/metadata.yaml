rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    trial_spec: "strategy: moving\np_expl_to_chain: 0.05\np_chain_to_expl: 0.01\n\
      robots: 10\nprey_distance: 1.8\nduration: 40.0\nseed: 0\ncamera_range_noise:
      0.02\ncamera_colour_noise: 0.002\nproximity_noise: 0.01\nr_init: 0.5\nlockstep:
      true\nstop_on_success: false\nsingle_process: false\nrecord_sensors: false\n\
      real_time_factor: 1.0\n"
  duration:
    nanoseconds: 40000000000
  files:
  - duration:
      nanoseconds: 40000000000
    message_count: 12964
    path: goal_search_failure.mcap
    starting_time:
      nanoseconds_since_epoch: 0
  message_count: 12964
  relative_file_paths:
  - goal_search_failure.mcap
  ros_distro: jazzy
  starting_time:
    nanoseconds_since_epoch: 0
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 401
    topic_metadata:
      name: /clock
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: rosgraph_msgs/msg/Clock
      type_description_hash: 
        RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564
  - message_count: 401
    topic_metadata:
      name: /sim/swarm_state
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/SwarmState
      type_description_hash: 
        RIHS01_bb145b67ae6ea8220a4a3d17e9371625c7419ea247eae5e080119e11b6673a76
  - message_count: 81
    topic_metadata:
      name: /sim/markers
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: visualization_msgs/msg/MarkerArray
      type_description_hash: 
        RIHS01_86cb8800b6fb05b5eff1abd7a56f62a5641d3ae9a1c29e78e67e704f1d067dcf
  - message_count: 81
    topic_metadata:
      name: /sim/poses
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: geometry_msgs/msg/PoseArray
      type_description_hash: 
        RIHS01_af0cc36d190e104d546d168d6b39df04fa4b4ccecf59cb4c9ed328d3d5004aa0
  - message_count: 400
    topic_metadata:
      name: /sbot_0/led
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/LedColour
      type_description_hash: 
        RIHS01_ded283d53020d97d81b62ac0125b104c719322e5bb2f115a215ac693cbbbfe85
  - message_count: 400
    topic_metadata:
      name: /sbot_0/wheel_speeds
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/WheelSpeeds
      type_description_hash: 
        RIHS01_e559d488ad5f2bd6d64634641bea8ede4f151b288ba97a34d04373a06b64daf8
  - message_count: 400
    topic_metadata:
      name: /sbot_0/status
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/ControllerStatus
      type_description_hash: 
        RIHS01_eb3c2040b566686eef3ec8f92255927ad1ec8e22e78d70e67c8a77a560a4dd04
  - message_count: 400
    topic_metadata:
      name: /sbot_1/led
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/LedColour
      type_description_hash: 
        RIHS01_ded283d53020d97d81b62ac0125b104c719322e5bb2f115a215ac693cbbbfe85
  - message_count: 400
    topic_metadata:
      name: /sbot_1/wheel_speeds
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/WheelSpeeds
      type_description_hash: 
        RIHS01_e559d488ad5f2bd6d64634641bea8ede4f151b288ba97a34d04373a06b64daf8
  - message_count: 400
    topic_metadata:
      name: /sbot_1/status
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/ControllerStatus
      type_description_hash: 
        RIHS01_eb3c2040b566686eef3ec8f92255927ad1ec8e22e78d70e67c8a77a560a4dd04
  - message_count: 400
    topic_metadata:
      name: /sbot_2/led
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/LedColour
      type_description_hash: 
        RIHS01_ded283d53020d97d81b62ac0125b104c719322e5bb2f115a215ac693cbbbfe85
  - message_count: 400
    topic_metadata:
      name: /sbot_2/wheel_speeds
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/WheelSpeeds
      type_description_hash: 
        RIHS01_e559d488ad5f2bd6d64634641bea8ede4f151b288ba97a34d04373a06b64daf8
  - message_count: 400
    topic_metadata:
      name: /sbot_2/status
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/ControllerStatus
      type_description_hash: 
        RIHS01_eb3c2040b566686eef3ec8f92255927ad1ec8e22e78d70e67c8a77a560a4dd04
  - message_count: 400
    topic_metadata:
      name: /sbot_3/led
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/LedColour
      type_description_hash: 
        RIHS01_ded283d53020d97d81b62ac0125b104c719322e5bb2f115a215ac693cbbbfe85
  - message_count: 400
    topic_metadata:
      name: /sbot_3/wheel_speeds
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/WheelSpeeds
      type_description_hash: 
        RIHS01_e559d488ad5f2bd6d64634641bea8ede4f151b288ba97a34d04373a06b64daf8
  - message_count: 400
    topic_metadata:
      name: /sbot_3/status
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/ControllerStatus
      type_description_hash: 
        RIHS01_eb3c2040b566686eef3ec8f92255927ad1ec8e22e78d70e67c8a77a560a4dd04
  - message_count: 400
    topic_metadata:
      name: /sbot_4/led
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/LedColour
      type_description_hash: 
        RIHS01_ded283d53020d97d81b62ac0125b104c719322e5bb2f115a215ac693cbbbfe85
  - message_count: 400
    topic_metadata:
      name: /sbot_4/wheel_speeds
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/WheelSpeeds
      type_description_hash: 
        RIHS01_e559d488ad5f2bd6d64634641bea8ede4f151b288ba97a34d04373a06b64daf8
  - message_count: 400
    topic_metadata:
      name: /sbot_4/status
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/ControllerStatus
      type_description_hash: 
        RIHS01_eb3c2040b566686eef3ec8f92255927ad1ec8e22e78d70e67c8a77a560a4dd04
  - message_count: 400
    topic_metadata:
      name: /sbot_5/led
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/LedColour
      type_description_hash: 
        RIHS01_ded283d53020d97d81b62ac0125b104c719322e5bb2f115a215ac693cbbbfe85
  - message_count: 400
    topic_metadata:
      name: /sbot_5/wheel_speeds
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/WheelSpeeds
      type_description_hash: 
        RIHS01_e559d488ad5f2bd6d64634641bea8ede4f151b288ba97a34d04373a06b64daf8
  - message_count: 400
    topic_metadata:
      name: /sbot_5/status
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/ControllerStatus
      type_description_hash: 
        RIHS01_eb3c2040b566686eef3ec8f92255927ad1ec8e22e78d70e67c8a77a560a4dd04
  - message_count: 400
    topic_metadata:
      name: /sbot_6/led
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/LedColour
      type_description_hash: 
        RIHS01_ded283d53020d97d81b62ac0125b104c719322e5bb2f115a215ac693cbbbfe85
  - message_count: 400
    topic_metadata:
      name: /sbot_6/wheel_speeds
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/WheelSpeeds
      type_description_hash: 
        RIHS01_e559d488ad5f2bd6d64634641bea8ede4f151b288ba97a34d04373a06b64daf8
  - message_count: 400
    topic_metadata:
      name: /sbot_6/status
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/ControllerStatus
      type_description_hash: 
        RIHS01_eb3c2040b566686eef3ec8f92255927ad1ec8e22e78d70e67c8a77a560a4dd04
  - message_count: 400
    topic_metadata:
      name: /sbot_7/led
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/LedColour
      type_description_hash: 
        RIHS01_ded283d53020d97d81b62ac0125b104c719322e5bb2f115a215ac693cbbbfe85
  - message_count: 400
    topic_metadata:
      name: /sbot_7/wheel_speeds
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/WheelSpeeds
      type_description_hash: 
        RIHS01_e559d488ad5f2bd6d64634641bea8ede4f151b288ba97a34d04373a06b64daf8
  - message_count: 400
    topic_metadata:
      name: /sbot_7/status
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/ControllerStatus
      type_description_hash: 
        RIHS01_eb3c2040b566686eef3ec8f92255927ad1ec8e22e78d70e67c8a77a560a4dd04
  - message_count: 400
    topic_metadata:
      name: /sbot_8/led
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/LedColour
      type_description_hash: 
        RIHS01_ded283d53020d97d81b62ac0125b104c719322e5bb2f115a215ac693cbbbfe85
  - message_count: 400
    topic_metadata:
      name: /sbot_8/wheel_speeds
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/WheelSpeeds
      type_description_hash: 
        RIHS01_e559d488ad5f2bd6d64634641bea8ede4f151b288ba97a34d04373a06b64daf8
  - message_count: 400
    topic_metadata:
      name: /sbot_8/status
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/ControllerStatus
      type_description_hash: 
        RIHS01_eb3c2040b566686eef3ec8f92255927ad1ec8e22e78d70e67c8a77a560a4dd04
  - message_count: 400
    topic_metadata:
      name: /sbot_9/led
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/LedColour
      type_description_hash: 
        RIHS01_ded283d53020d97d81b62ac0125b104c719322e5bb2f115a215ac693cbbbfe85
  - message_count: 400
    topic_metadata:
      name: /sbot_9/wheel_speeds
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/WheelSpeeds
      type_description_hash: 
        RIHS01_e559d488ad5f2bd6d64634641bea8ede4f151b288ba97a34d04373a06b64daf8
  - message_count: 400
    topic_metadata:
      name: /sbot_9/status
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: swarm_interfaces/msg/ControllerStatus
      type_description_hash: 
        RIHS01_eb3c2040b566686eef3ec8f92255927ad1ec8e22e78d70e67c8a77a560a4dd04
  - message_count: 0
    topic_metadata:
      name: /sim/faults
      offered_qos_profiles: []
      serialization_format: cdr
      type: std_msgs/msg/String
      type_description_hash: 
        RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18
  - message_count: 0
    topic_metadata:
      name: /sim/intruders
      offered_qos_profiles: []
      serialization_format: cdr
      type: std_msgs/msg/String
      type_description_hash: 
        RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18
  - message_count: 0
    topic_metadata:
      name: /recorder/intruders
      offered_qos_profiles: []
      serialization_format: cdr
      type: std_msgs/msg/String
      type_description_hash: 
        RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18
  version: 9
