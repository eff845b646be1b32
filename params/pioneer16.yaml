# A Pioneer 2-DX-like base: 16 sonars in a front and a rear array (not a ring), 15 degree
# field of view, 0-5 m. Positions after the common Stage/Player description of the base.
# Units: metres, degrees where the key says _deg, seconds.
name: pioneer16
description: Pioneer 2-DX-like, 16 sonars in front and rear arrays
robot_radius: 0.26
sensors:
  - {id: 0, x: 0.075, y: 0.130, yaw_deg: 90}
  - {id: 1, x: 0.115, y: 0.115, yaw_deg: 50}
  - {id: 2, x: 0.150, y: 0.080, yaw_deg: 30}
  - {id: 3, x: 0.170, y: 0.025, yaw_deg: 10}
  - {id: 4, x: 0.170, y: -0.025, yaw_deg: -10}
  - {id: 5, x: 0.150, y: -0.080, yaw_deg: -30}
  - {id: 6, x: 0.115, y: -0.115, yaw_deg: -50}
  - {id: 7, x: 0.075, y: -0.130, yaw_deg: -90}
  - {id: 8, x: -0.155, y: -0.130, yaw_deg: -90}
  - {id: 9, x: -0.195, y: -0.115, yaw_deg: -130}
  - {id: 10, x: -0.230, y: -0.080, yaw_deg: -150}
  - {id: 11, x: -0.240, y: -0.025, yaw_deg: -170}
  - {id: 12, x: -0.240, y: 0.025, yaw_deg: 170}
  - {id: 13, x: -0.230, y: 0.080, yaw_deg: 150}
  - {id: 14, x: -0.195, y: 0.115, yaw_deg: 130}
  - {id: 15, x: -0.155, y: 0.130, yaw_deg: 90}
beam:
  main_lobe_half_angle_deg: 7.5    # 15 degree field of view
  side_lobe_half_angle_deg: 20.0
  side_lobe_max_range: 0.6
  plane_visibility_deg: 10.0
  corner_visibility_deg: 22.0
  edge_visibility_deg: 6.0
  diffuse_max_incidence_deg: 70.0
  max_bounces: 3
range:
  min: 0.1
  max: 5.0
  noise_sd: 0.01
  noise_fraction: 0.01
firing:
  bank_count: 8                # sonar i fires in bank i mod 8: front and rear pairs together
  ring_rate_hz: 5.0
motion:
  speed: 0.3
  turn_rate: 0.8
  clearance_margin: 0.1
