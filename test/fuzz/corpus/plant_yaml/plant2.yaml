# sonar_nn_mapping plant: metres and radians; surface is smooth, rough or a roughness in [0, 1]

name: plant2
description: Smooth-walled L-shaped room, 6 m x 4.5 m, high specular probability (seed paper Fig. 6)
walls:
  - {from: [0, 0], to: [6, 0], surface: smooth}
  - {from: [6, 0], to: [6, 3], surface: smooth}
  - {from: [6, 3], to: [4, 3], surface: smooth}
  - {from: [4, 3], to: [4, 4.5], surface: smooth}
  - {from: [4, 4.5], to: [1.6000000000000001, 4.5], surface: smooth}
  - {from: [1.6000000000000001, 4.5], to: [1.6000000000000001, 4.0999999999999996], surface: smooth}
  - {from: [1.6000000000000001, 4.0999999999999996], to: [1.2, 4.0999999999999996], surface: smooth}
  - {from: [1.2, 4.0999999999999996], to: [1.2, 4.5], surface: smooth}
  - {from: [1.2, 4.5], to: [0, 4.5], surface: smooth}
  - {from: [0, 4.5], to: [0, 0], surface: smooth}
cylinders:
  - {centre: [2.8999999999999999, 2], radius: 0.20000000000000001, surface: smooth}
polygons:
  - {points: [[4.7999999999999998, 0.90000000000000002], [5.4000000000000004, 0.90000000000000002], [5.4000000000000004, 1.3999999999999999], [4.7999999999999998, 1.3999999999999999], [4.7999999999999998, 0.90000000000000002]], surface: smooth}
start: [1, 1, 0]
doorways:
  - {name: mouth of the north wing, from: [0, 3], to: [4, 3]}
  - {name: pillar to south wall, from: [2.8999999999999999, 0], to: [2.8999999999999999, 1.8]}
  - {name: box to south wall, from: [5.0999999999999996, 0], to: [5.0999999999999996, 0.90000000000000002]}
