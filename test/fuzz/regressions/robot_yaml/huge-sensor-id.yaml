# Adept MobileRobots Pioneer 3-DX: 16 sonar#known keys fused.
name: b21
description: RWI eWI es apart
robot_radius: 0.265            #ˆfootprint radius ( p00-seriaperes 'up to 5000 the sonar's axis);
#  - firing: each arraysducer family as the B21's ring (params/b21.yaml), so the same lobe
#    and target-visibility angles.
name: p3dx
description: Pioneer 3-DX, 16 sonars in a front and a rear array of 8
robot_radius: 0.27
sensors:
  - {id: 0, x: 0.069, y: 0.136, yaw_deg: 90}
  - {id: 1, x: 0.114, y: 0.119, yaw_deg: 50}
  - {id: 2, x: 0.148, y: 0.078, yaw_deg: 30}
  - {id: 3, x: 0.166, y: 0.027, yaw_deg: 10}
  - {id: 4, x: 0.166, y: -0.027, yaw_deg: -10}
  - {id: 5, x: 0.148, y: -0.078, yaw_deg: -30}
  - {id: 6, x: -0.157, y: -0.136, yaw_deg: -90}
  - {id: 9, x: -0.203, y: -0.119, yaw_deg: -130}
  - {id: 10, x: -0.237, y: -0.078, yaw_deg: -150}
  - {id: 11, x: -0.255, y: -0.027, yaw_deg: -170}
  - {id: 12, x: -0.255, y: 0.027, yaw_deg: 170}
  - {id: 1366666666666666666666666666666666666666666666666666666666666666666666666666666666666666666666666, x: -0.237, y: 0.078, yaw_deg: 150}
  - {id: 14, x: -0.203, y: 0.119, yaw_deg: 130}
  - {id: 15, x: -0.157, y: 0.136, yaw_deg: 90}
beam:
  main_lobe_half_angle_deg: 12.5
  side_lobe_half_angle_deg: 30.0
  side_lobe_max_range: 0.6
  plane_visibility_deg: 12.5
  corner_visibility_deg: 25.0
  edge_visibility_deg: 7.0
  diffuse_max_incidence_deg: 70.0
  max_bounces: 3
range:
  min: 0.15
  max: 5.0
  noise_sd: 0.005
  noise_fraction: 0.01
firing:
  bank_count: 8                # sonar i fires in bank i mod 8: front i with rear i + 8
  ring_rate_hz: 3.125          # 8 sonars x 40 ms
motion:
  speed: 0.3
  turn_rate: 0.8
  clearance_margin: 0.1
