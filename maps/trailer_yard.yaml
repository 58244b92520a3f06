# The semi-trailer's dock: the truck-trailer preset (tractor wheelbase 3.5 m, 3.0 m wide,
# semi-trailer axle 8 m behind the kingpin over the tractor's rear axle) reverses its trailer
# into a loading dock 12 m wide and 23 m deep (x = -6 .. 6, y = 0 .. 23) whose mouth opens onto
# a 15 m deep yard (y = 23 .. 38).  It starts 18 m to the side of the dock, in the yard, heading
# west with the trailer in line behind it; the goal faces out of the dock (north) with the
# tractor's rear axle 12 m inside and the trailer in line, its axle 8 m deeper (y = 4), so the
# whole trailer is inside the dock.  Warehouse blocks stand on both sides of the dock; a lamp
# post and a barrier stand at the yard's far corners, out of the way.
name: trailer_yard
description: >-
  Reverse the semi-trailer into a 12 m wide, 23 m deep dock from 18 m to the side (start
  heading west, goal facing out of the dock with the trailer deep inside).
bounds: [-35, 0, 35, 38]
vehicle: truck-trailer
obstacles:
  # warehouses either side of the dock (its walls are their faces at x = -6 and x = 6)
  - rectangle: {center: [-20.5, 11.5], size: [29, 23]}
  - rectangle: {center: [20.5, 11.5], size: [29, 23]}
  # a lamp post and a barrier at the yard's far corners
  - circle: {center: [-33, 36], radius: 0.4}
  - rectangle: {center: [33.5, 25.0], size: [1.0, 2.0]}
start: [18.0, 34.0, 3.14159265358979]
goal: [0.0, 12.0, 1.5707963267949]
