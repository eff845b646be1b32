# sonar_nn_mapping plant: metres and radians; surface is smooth, rough or a roughness in [0, 1]

name: random-7-mixed
description: Random plant, seed 7, mixed surfaces, 2 rooms
walls:
  - {from: [0, 0], to: [0, 2.8999999999999999], surface: 0.48999999999999999}
  - {from: [4.3499999999999996, 0], to: [4.3499999999999996, 0.63258128723027174], surface: smooth}
  - {from: [4.3499999999999996, 1.6487373110097145], to: [4.3499999999999996, 2.8999999999999999], surface: smooth}
  - {from: [7.25, 0], to: [7.25, 2.8999999999999999], surface: 0.58999999999999997}
  - {from: [0, 0], to: [7.25, 0], surface: 0.81000000000000005}
  - {from: [0, 2.8999999999999999], to: [7.25, 2.8999999999999999], surface: rough}
cylinders:
  - {centre: [5.9711264045120584, 1.6580032839485972], radius: 0.19, surface: smooth}
start: [2.1749999999999998, 1.45, 0]
doorways:
  - {name: door 1, from: [4.3499999999999996, 0.63258128723027174], to: [4.3499999999999996, 1.6487373110097145]}
