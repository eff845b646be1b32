# Adept MobileRobots Pioneer 3-DX: front sonar array only (8 sonars at +-10, +-30, +-50, +-90 degrees).
# Units: metres, degrees where the key says _deg, seconds (keys as in b21.yaml).
# Where the numbers come from:
#  - sonar mounts: ARIA's robot parameter file for the P3-DX (params/p3dx.p, "SonarUnit
#    <number> <x mm> <y mm> <heading deg>"), converted to metres; ARIA's sonar numbers are the
#    ids, so RosAria's cloud and ARIA's logs name the same sonars;
#  - footprint: ARIA's RobotRadius 250 mm; the body is 511 x 425 mm (RobotLength, RobotWidth),
#    so 0.27 m covers its corners at the rear; the turning centre is 210 mm behind the front
#    and 301 mm ahead of the rear (RobotLengthFront, RobotLengthRear), so the body covers a
#    circle of 0.21 m about it whatever the heading (clearing_radius: cells the map frees);
#  - range: the Pioneer's SensComp/Polaroid 600-series transducers with the 6500 ranging board
#    read from about 0.15 m; ARIA reports ranges up to 5000 mm and a burst with no echo as
#    5000 mm (RosAria's cloud: a point 5 m out along the sonar's axis);
#  - firing: each array's sonars are polled one after another, 40 ms each (25 Hz per array),
#    the front and rear arrays in parallel, so sonar i and sonar i + 8 fire together and a full
#    cycle of 8 takes 320 ms (3.125 Hz);
#  - beam: the same transducer family as the B21's ring (params/b21.yaml), so the same lobe
#    and target-visibility angles.
name: p3dx_front
description: Pioneer 3-DX, front sonar array only (8 sonars at +-10, +-30, +-50, +-90 degrees)
robot_radius: 0.27
clearing_radius: 0.21
sensors:
  - {id: 0, x: 0.069, y: 0.136, yaw_deg: 90}
  - {id: 1, x: 0.114, y: 0.119, yaw_deg: 50}
  - {id: 2, x: 0.148, y: 0.078, yaw_deg: 30}
  - {id: 3, x: 0.166, y: 0.027, yaw_deg: 10}
  - {id: 4, x: 0.166, y: -0.027, yaw_deg: -10}
  - {id: 5, x: 0.148, y: -0.078, yaw_deg: -30}
  - {id: 6, x: 0.114, y: -0.119, yaw_deg: -50}
  - {id: 7, x: 0.069, y: -0.136, yaw_deg: -90}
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
  bank_count: 8                # one sonar a bank, 0 to 7 in turn
  ring_rate_hz: 3.125          # 8 sonars x 40 ms
motion:
  speed: 0.3
  turn_rate: 0.8
  clearance_margin: 0.1
