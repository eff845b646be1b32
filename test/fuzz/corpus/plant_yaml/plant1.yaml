# sonar_nn_mapping plant: metres and radians; surface is smooth, rough or a roughness in [0, 1]

name: plant1
description: Smooth veneered-wood room, 4.8 m x 3.6 m, with a cabinet and a pillar (seed paper Figs. 2-4)
walls:
  - {from: [0, 0], to: [4.7999999999999998, 0], surface: smooth}
  - {from: [4.7999999999999998, 0], to: [4.7999999999999998, 3.6000000000000001], surface: smooth}
  - {from: [4.7999999999999998, 3.6000000000000001], to: [0, 3.6000000000000001], surface: smooth}
  - {from: [0, 3.6000000000000001], to: [0, 0], surface: smooth}
cylinders:
  - {centre: [1.3999999999999999, 2.5], radius: 0.14999999999999999, surface: smooth}
polygons:
  - {points: [[3.2999999999999998, 2.5], [4.0999999999999996, 2.5], [4.0999999999999996, 3], [3.2999999999999998, 3], [3.2999999999999998, 2.5]], surface: smooth}
start: [1.2, 1.2, 0]
waypoints:
  - [1.2, 1.2]
  - [3.6000000000000001, 1.2]
  - [2.3999999999999999, 1.8]
doorways:
  - {name: pillar to north wall, from: [1.3999999999999999, 2.6499999999999999], to: [1.3999999999999999, 3.6000000000000001]}
  - {name: pillar to cabinet, from: [1.55, 2.75], to: [3.2999999999999998, 2.75]}
