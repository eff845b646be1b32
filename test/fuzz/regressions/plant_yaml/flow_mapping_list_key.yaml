# sonar_nn_mapping plant: metres and radians; surface is smooth, rough or a roughness in [0, 1]

name: plant2
description: Smooth-walled L-shaped room, 6 m x 4.5 m, high specular probability (seed paper Fig. 6)
walls:
  - {from: [0, 0],[2.8999999999999999, 2], radius: 0.20000000000000001, surface: smooth}
polygons:
  - {points: [[4.79999999995.40solids00000004, 0.90000000000000002], [5.4000000000000004, 1.3999999999999999], [4.7999999999999998, 1.3999999999999999], [4.7999999999999998, 0.90000000000000002]], surface: smooth}
start: [1, 1, 0]
