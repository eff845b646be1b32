# sonar_nn_mapping plant: metres and radians; surface is smooth, rough or a roughness in [0, 1]

name: corridor1
description: "Corridor 10 m x 1.8 m: the south wall painted (rough), the north wall tiled (smooth), with a door recess (seed paper Fig. 8)"
walls:
  - {from: [0, 0], to: [10, 0], surface: rough}
  - {from: [10, 0], to: [10, 1.8], surface: rough}
  - {from: [10, 1.8], to: [6, 1.8], surface: smooth}
  - {from: [6, 1.8], to: [6, 2.1000000000000001], surface: smooth}
  - {from: [6, 2.1000000000000001], to: [5, 2.1000000000000001], surface: smooth}
  - {from: [5, 2.1000000000000001], to: [5, 1.8], surface: smooth}
  - {from: [5, 1.8], to: [0, 1.8], surface: smooth}
  - {from: [0, 1.8], to: [0, 0], surface: rough}
start: [0.69999999999999996, 0.90000000000000002, 0]
doorways:
  - {name: west part, from: [2.5, 0], to: [2.5, 1.8]}
  - {name: east part, from: [8, 0], to: [8, 1.8]}
