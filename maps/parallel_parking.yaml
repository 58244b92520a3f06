# Parallel parking between two parked cars along a kerb.
# The gap is 7.5 m long (1.67 car lengths): too short to drive in forwards, so the car must
# pass the gap and reverse into it (a real parallel-parking manoeuvre, with cusps).
name: parallel_parking
description: >-
  Street with a kerb along the bottom and a row of parked cars; park in the 7.5 m gap
  between the cars at x = 9.25 .. 16.75, reversing in.
bounds: [0, 0, 32, 12]
vehicle: car            # 4.5 m x 1.8 m, wheelbase 2.7 m, turning radius 3.95 m
obstacles:
  # kerb (bottom) and the far side of the street (top)
  - rectangle: {center: [16, 0.25], size: [32, 0.5]}
  - rectangle: {center: [16, 11.75], size: [32, 0.5]}
  # parked cars along the kerb, 4.5 m x 1.8 m
  - rectangle: {center: [7.0, 1.65], size: [4.5, 1.8]}
  - rectangle: {center: [19.0, 1.65], size: [4.5, 1.8]}
  - rectangle: {center: [24.5, 1.7], size: [4.5, 1.8], yaw: 0.02}
  - rectangle: {center: [1.5, 1.65], size: [4.5, 1.8]}
  # a car parked on the far side
  - rectangle: {center: [12.0, 10.55], size: [4.5, 1.8]}
# rear-axle centre and heading (rad); the goal body spans x = 10.75 .. 15.25
start: [2.5, 5.5, 0.0]
goal: [11.6, 1.75, 0.0]
