# sonar_nn_mapping plant: metres and radians; surface is smooth, rough or a roughness in [0, 1]

name: corridor2
description: L-shaped corridor with wooden (smooth) walls, 1.6 m wide, 8 m and 5 m legs (seed paper Fig. 9)
walls:
  - {from: [0, 0], to: [8, 0], surface: smooth}
  - {from: [8, 0], to: [8, 5], surface: smooth}
  - {from: [8, 5], to: [6.4000000000000004, 5], surface: smooth}
  - {from: [6.4000000000000004, 5], to: [6.4000000000000004, 1.6000000000000001], surface: smooth}
  - {from: [6.4000000000000004, 1.6000000000000001], to: [0, 1.6000000000000001], surface: smooth}
  - {from: [0, 1.6000000000000001], to: [0, 0], surface: smooth}
start: [0.69999999999999996, 0.80000000000000004, 0]
doorways:
  - {name: long leg, from: [4, 0], to: [4, 1.6000000000000001]}
  - {name: short leg, from: [6.4000000000000004, 3.2999999999999998], to: [8, 3.2999999999999998]}
