# A forward docking lane: the truck-trailer drives forward from the yard's west side, turns
# left into a 7 m wide lane between two warehouses (x = 56 .. 63, from y = 22 to the north
# edge) and stops with the whole trailer inside the lane.  The yard south of the lane is 22 m
# deep, room for the semi-trailer's off-tracking in the 90 degree turn.
name: trailer_lane
description: >-
  Drive the semi-trailer forward into a 7 m wide docking lane, turning left from the yard.
bounds: [0, 0, 90, 50]
vehicle: truck-trailer
obstacles:
  # the warehouses either side of the lane
  - rectangle: {center: [28.0, 36.0], size: [56, 28]}
  - rectangle: {center: [76.5, 36.0], size: [27, 28]}
  # parked trailers along the south edge and a kiosk in the yard's south-east corner
  - rectangle: {center: [20.0, 2.0], size: [13.6, 2.5]}
  - rectangle: {center: [40.0, 2.0], size: [13.6, 2.5]}
  - rectangle: {center: [85.0, 4.0], size: [3, 3]}
start: [14.0, 12.0, 0.0]
goal: [59.5, 42.0, 1.5707963267949]
