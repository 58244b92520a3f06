# A 4 x 4 maze of 10 m cells with 0.6 m walls (corridors 9.4 m wide); one way through.
# Start in the south-west cell, goal in the dead-end cell east of the middle (x 30..40,
# y 20..30), reached only via the north row.  Two side branches are dead ends.
name: maze
description: >-
  4 x 4 cell maze (spanning-tree layout); a long winding route with 180-degree turns.
bounds: [0, 0, 40, 40]
vehicle: car
obstacles:
  - rectangle: {center: [5, 10], size: [10.6, 0.6]}
  - rectangle: {center: [10, 25], size: [0.6, 10.6]}
  - rectangle: {center: [15, 10], size: [10.6, 0.6]}
  - rectangle: {center: [15, 30], size: [10.6, 0.6]}
  - rectangle: {center: [25, 10], size: [10.6, 0.6]}
  - rectangle: {center: [25, 20], size: [10.6, 0.6]}
  - rectangle: {center: [30, 25], size: [0.6, 10.6]}
  - rectangle: {center: [25, 30], size: [10.6, 0.6]}
  - rectangle: {center: [35, 20], size: [10.6, 0.6]}
start: [3.0, 5.0, 0.0]
goal: [35.0, 25.5, -1.5707963]
