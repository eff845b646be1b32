# RWI B21 (the seed paper's robot): one ring of 24 Polaroid transducers.
# Units: metres, degrees where the key says _deg, seconds. Every key is required except
# those marked "optional", whose default is given; unknown keys are refused.
name: b21
description: RWI B21 body ring, 24 Polaroid 600-series sonars, 15 degrees apart
robot_radius: 0.265            # footprint radius (B21 diameter about 0.53 m)
ring:
  count: 24                    # sonars in the ring
  radius: 0.26                 # distance of each transducer from the robot centre
  first_angle_deg: 0.0         # sonar 0 looks straight ahead (+x)
  step_deg: 15.0               # counter-clockwise spacing
beam:
  main_lobe_half_angle_deg: 12.5   # Polaroid main lobe, about 25 degrees wide at -3 dB
  side_lobe_half_angle_deg: 30.0   # side lobes reach this far off the axis ... (optional, default 0: none)
  side_lobe_max_range: 0.6         # ... but return echoes only from surfaces this near (optional, default 0)
  plane_visibility_deg: 12.5       # a smooth plane echoes when its normal is this close to the axis
  corner_visibility_deg: 25.0      # concave corners (retro-reflectors) are seen further off axis
  edge_visibility_deg: 7.0         # convex edges give weak echoes, seen only near the axis
  diffuse_max_incidence_deg: 70.0  # a fully rough surface scatters echoes back up to this incidence
  max_bounces: 3                   # specular reflections traced for multi-path (too long) readings
range:
  min: 0.15                    # blanking: nearer surfaces read as this value
  max: 6.0                     # no echo within range is reported as this value
  noise_sd: 0.005              # constant range noise, 1 sigma
  noise_fraction: 0.01         # proportional range noise (about 1% for the 6500 ranging board)
firing:
  bank_count: 6                # sonar i fires in bank i mod 6: four sonars 90 degrees apart at once
  ring_rate_hz: 4.0            # complete rings per second
motion:                        # optional, and so is each key in it, with these defaults
  speed: 0.3                   # forward speed on simulated trajectories
  turn_rate: 0.8               # turn-in-place rate, rad/s
  clearance_margin: 0.1        # kept between the footprint and any surface when planning paths
