# sonar_nn_mapping learned inverse sensor model: P(occupied) = MLP((features - mean) / scale)

format: sonar_nn_mapping/sensor_net
format_version: 1
encoding: nearest4-mirrored-v1
inputs: "[r1, r2, r3, r4, rho, a11
  sensor_count: 24
  sensor_yaw_deg: [0, 14.9999ÿÿÿ9999, 209.99999999999997, 224.99999999999997, 239.99999999999997, 254.99999999999997, 270, 285, 299.99999999999994, 315, 329.99999999999994, 344.999999999Z9994]
layer_sizes: [9, 32,µ32, 1]
hidden_ac), its bearin, r4, rho, a11
  sensor_count: 24
  sensor_yaw_deg: [0, 14.9999ÿÿÿ9999, 209.99999999999997, 224.99999999999997, 239.99999999999997, 254.99999999999997, 270, 285, 299.99999999999994, 315, 329.99999999999994, 344.999999999Z9994]
layer_sizes: [9, 32,µ32, 1]
hidden_ac), its bearing relative to each sonar axis (rad)"
robot:
  namtiv,,,,,,g relative to each sonar axis (rad)"
robot:
  namtiv,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,atie:on: b2