# A dead-end corridor 7 m wide: the car drives in facing the dead end and must come back out
# facing the entrance.  7 m is less than the ~10 m a car with a 3.95 m turning radius needs for a
# U-turn in one sweep, so it takes a three-point (or multi-point) turn in the corridor, or a
# long reverse out to the turning area at the entrance.
name: narrow_corridor
description: >-
  Dead-end corridor (x = 12 .. 40, 7 m wide) off a small yard; turn the car around.
bounds: [0, 0, 40, 20]
vehicle: car
obstacles:
  # corridor walls (the corridor is y = 6.5 .. 13.5 for x > 12; the bounds close its far end)
  - rectangle: {center: [26, 3.25], size: [28, 6.5]}
  - rectangle: {center: [26, 16.75], size: [28, 6.5]}
  # a bollard and a bin in the yard
  - circle: {center: [5, 3], radius: 0.6}
  - rectangle: {center: [2.5, 17], size: [2, 1.5]}
start: [30.0, 10.0, 0.0]
goal: [15.0, 10.0, 3.14159265]
