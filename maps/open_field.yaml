# An open field with scattered obstacles of every kind; gaps between them are at least 4 m.
name: open_field
description: >-
  50 m x 40 m field with rocks, trees and sheds; drive from the west edge to a pose
  in the north-east facing north.
bounds: [0, 0, 50, 40]
vehicle: car
obstacles:
  - circle: {center: [12, 20], radius: 2.0}
  - circle: {center: [20, 10], radius: 1.5}
  - circle: {center: [21, 30], radius: 2.5}
  - circle: {center: [33, 21], radius: 1.8}
  - circle: {center: [41, 9], radius: 1.2}
  - circle: {center: [8, 33], radius: 1.0}
  - rectangle: {center: [27, 18], size: [6, 3], yaw: 0.5}
  - rectangle: {center: [14, 5], size: [4, 2.5], yaw: -0.3}
  - rectangle: {center: [38, 32], size: [5, 2], yaw: 1.2}
  - rectangle: {center: [45, 20], size: [3, 6]}
  - polygon: [[28, 26], [32, 27], [31, 31], [27, 30]]
  - polygon: [[6, 10], [9, 12], [7, 15], [4, 13]]
  - polygon: [[36, 13], [40, 14], [41, 17], [37, 18.5], [35, 16]]
  - polygon: [[16, 36], [22, 37], [19, 39.5]]
start: [2.0, 20.0, 0.0]
goal: [45.0, 28.0, 1.5707963]
