# A loading yard: a warehouse along the north edge with loading docks (dividers 6 m long, bays
# 3.7 m wide), semi-trailers docked at some bays and parked in the yard.  The passenger car
# must reverse into the free dock bay at x = 32, nose out.  (This was trailer_yard.yaml before
# articulated vehicles existed; trailer_yard.yaml is now the semi-trailer's dock.)
name: loading_yard
description: >-
  Loading yard with docks; the car reverses into the free dock at x = 32 between dock
  dividers.
bounds: [0, 0, 60, 40]
vehicle: car
obstacles:
  # warehouse building
  - rectangle: {center: [30, 38], size: [44, 4]}
  # dock dividers (0.3 m walls, y = 30 .. 36), bays 3.7 m wide between them
  - rectangle: {center: [14, 33], size: [0.3, 6]}
  - rectangle: {center: [18, 33], size: [0.3, 6]}
  - rectangle: {center: [22, 33], size: [0.3, 6]}
  - rectangle: {center: [26, 33], size: [0.3, 6]}
  - rectangle: {center: [30, 33], size: [0.3, 6]}
  - rectangle: {center: [34, 33], size: [0.3, 6]}
  - rectangle: {center: [38, 33], size: [0.3, 6]}
  - rectangle: {center: [42, 33], size: [0.3, 6]}
  - rectangle: {center: [46, 33], size: [0.3, 6]}
  # semi-trailers (13.6 m x 2.5 m) docked at the bays x = 16, 20 and 44
  - rectangle: {center: [16, 29.2], size: [2.5, 13.6]}
  - rectangle: {center: [20, 29.2], size: [2.5, 13.6]}
  - rectangle: {center: [44, 29.2], size: [2.5, 13.6]}
  # trailers parked in the yard, one at an angle
  - rectangle: {center: [12, 4], size: [13.6, 2.5]}
  - rectangle: {center: [30, 4], size: [13.6, 2.5]}
  - rectangle: {center: [50, 9], size: [13.6, 2.5], yaw: 0.35}
  # a guard hut and a lamp post
  - rectangle: {center: [3, 36], size: [3, 3]}
  - circle: {center: [38, 16], radius: 0.4}
start: [3.0, 15.0, 0.0]
goal: [32.0, 34.8, -1.5707963]
