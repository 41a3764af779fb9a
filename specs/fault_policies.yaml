# yaml-language-server: $schema=../schemas/policies.schema.json
#
# POL1..POL10 of Ju & Son, Sec. 4.3, in the paper's words.  Each specification in this
# folder lists the policies it implements (`policies:`); docs/paper-models.md says how.
kind: policies
name: field_policies
description: The ten design policies of Sec. 4.3 (Ju & Son) and the fault policies of issue 16.
policies:
  - {id: POL1, title: "Arm before take-off",
     text: "Arming must be in operation before the UAV takes off (i.e., hovering)."}
  - {id: POL2, title: "Mission assigned while arming, performed from hovering",
     text: "The mission is assigned while the UAV is arming and performed while the UAV is hovering."}
  - {id: POL3, title: "UAV lands after the UGV mission",
     text: "When UGV completes its mission, the UAV lands and waits for the next mission."}
  - {id: POL4, title: "Formation on connection",
     text: "UGVs form a desired formation when the network is connected."}
  - {id: POL5, title: "Receive and start while stopped",
     text: "UGVs receive a mission and start while the UGV is stop."}
  - {id: POL6, title: "Missions in formation",
     text: "UGVs perform missions forming formations."}
  - {id: POL7, title: "End of mission",
     text: "At the end of the mission, the UAV remains hovering and the UGV remains stopped."}
  - {id: POL8, title: "Obstacle avoidance first",
     text: "If an obstacle is found while the robot is moving, obstacle avoidance is the priority and guaranteed."}
  - {id: POL9, title: "No duplicate missions",
     text: "Duplicate missions are not assigned to each robot."}
  - {id: POL10, title: "Wait for the next mission",
     text: "When the mission is over, wait for the next mission."}
  - {id: POL11, title: "Stop on a sensor failure",
     text: "If the lidar of a UGV fails, the UGV stops: it starts, follows or keeps no mission or formation until the lidar works again."}
  - {id: POL12, title: "Hold on a lost link",
     text: "If the radio link of a UGV is lost, the UGV stops: it starts, follows or keeps no mission or formation until the link works again."}
