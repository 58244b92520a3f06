# A 5 x 5 maze of 8 m cells with 0.5 m walls (corridors 7.5 m wide), generated as a random
# spanning tree (depth-first, seed 4): exactly one route from the south-west cell to the
# north-east cell, 15 cells long, with dead ends and two 180-degree turns around wall ends.
name: maze
description: >-
  5 x 5 cell maze (spanning tree, one route); start south-west, goal north-east.
bounds: [0, 0, 40, 40]
vehicle: car
obstacles:
  - rectangle: {center: [4, 8], size: [8.5, 0.5]}
  - rectangle: {center: [8, 12], size: [0.5, 8.5]}
  - rectangle: {center: [8, 28], size: [0.5, 8.5]}
  - rectangle: {center: [16, 4], size: [0.5, 8.5]}
  - rectangle: {center: [12, 16], size: [8.5, 0.5]}
  - rectangle: {center: [16, 20], size: [0.5, 8.5]}
  - rectangle: {center: [16, 28], size: [0.5, 8.5]}
  - rectangle: {center: [12, 32], size: [8.5, 0.5]}
  - rectangle: {center: [24, 12], size: [0.5, 8.5]}
  - rectangle: {center: [20, 16], size: [8.5, 0.5]}
  - rectangle: {center: [24, 28], size: [0.5, 8.5]}
  - rectangle: {center: [32, 4], size: [0.5, 8.5]}
  - rectangle: {center: [28, 16], size: [8.5, 0.5]}
  - rectangle: {center: [28, 24], size: [8.5, 0.5]}
  - rectangle: {center: [28, 32], size: [8.5, 0.5]}
  - rectangle: {center: [36, 24], size: [8.5, 0.5]}
start: [2.6, 4.0, 0.0]
goal: [34.6, 36.0, 0.0]
