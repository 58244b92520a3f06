# Perpendicular bay parking: two rows of 2.6 m bays facing a 6.5 m aisle.
# One bay in the top row is free (between two parked cars); the goal is reversed into it,
# nose towards the aisle.  The free opening between the neighbours is 3.4 m (1.9 x car width).
name: bay_parking
description: >-
  Car park with two rows of perpendicular bays; reverse into the free bay at x = 15.
bounds: [0, 0, 30, 18]
vehicle: car
obstacles:
  # walls behind the bay rows
  - rectangle: {center: [15, 0.25], size: [30, 0.5]}
  - rectangle: {center: [15, 17.75], size: [30, 0.5]}
  # bay rows: bottom y = 0.5 .. 5.5, top y = 12 .. 17; the aisle between is 6.5 m wide
  # parked cars in the bottom row (4.5 m x 1.8 m, centred in their bays)
  - rectangle: {center: [2.0, 3.0], size: [1.8, 4.5]}
  - rectangle: {center: [4.6, 3.0], size: [1.8, 4.5]}
  - rectangle: {center: [7.2, 3.0], size: [1.8, 4.5]}
  - rectangle: {center: [9.8, 3.0], size: [1.8, 4.5]}
  - rectangle: {center: [12.4, 3.0], size: [1.8, 4.5]}
  - rectangle: {center: [15.0, 3.0], size: [1.8, 4.5]}
  - rectangle: {center: [17.6, 3.0], size: [1.8, 4.5]}
  - rectangle: {center: [20.2, 3.0], size: [1.8, 4.5]}
  - rectangle: {center: [25.4, 3.0], size: [1.8, 4.5]}
  - rectangle: {center: [28.0, 3.0], size: [1.8, 4.5]}
  # parked cars in the top row; the bay at x = 15 is free
  - rectangle: {center: [2.0, 14.5], size: [1.8, 4.5]}
  - rectangle: {center: [7.2, 14.5], size: [1.8, 4.5]}
  - rectangle: {center: [9.8, 14.5], size: [1.8, 4.5]}
  - rectangle: {center: [12.4, 14.5], size: [1.8, 4.5]}
  - rectangle: {center: [17.6, 14.5], size: [1.8, 4.5]}
  - rectangle: {center: [20.2, 14.5], size: [1.8, 4.5]}
  - rectangle: {center: [22.8, 14.5], size: [1.8, 4.5]}
  - rectangle: {center: [25.4, 14.5], size: [1.8, 4.5]}
  - rectangle: {center: [28.0, 14.5], size: [1.8, 4.5]}
  # bay dividers (kerb stones) at the back of the free bay
  - rectangle: {center: [13.7, 16.6], size: [0.15, 0.8]}
  - rectangle: {center: [16.3, 16.6], size: [0.15, 0.8]}
# start in the aisle heading east; goal nose out (yaw -pi/2), body y = 12.25 .. 16.75
start: [2.0, 8.75, 0.0]
goal: [15.0, 15.9, -1.5707963]
