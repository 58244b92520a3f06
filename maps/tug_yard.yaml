# An airport apron: the tug-2 preset (a baggage tug pulling two 2.6 m carts on drawbars) brings
# its carts from the terminal's west side to the baggage hall door.  Aircraft stands (wings
# and fuselages as rectangles) and parked cart trains line the apron; the tug drives forward
# around the stand and ends heading east, both carts in line, in front of the door opening
# (5 m wide) in the hall's west wall.
name: tug_yard
description: >-
  Tow two baggage carts forward round an aircraft stand to the baggage hall door.
bounds: [0, 0, 60, 36]
vehicle: tug-2
obstacles:
  # the baggage hall (east), with a 5 m door opening at y = 17.5 .. 22.5 in its west wall
  - rectangle: {center: [55.0, 8.75], size: [10, 17.5]}
  - rectangle: {center: [55.0, 29.25], size: [10, 13.5]}
  # an aircraft on its stand: fuselage and wings
  - rectangle: {center: [22.0, 18.0], size: [3.5, 20]}
  - rectangle: {center: [22.0, 20.0], size: [22, 2.5]}
  # parked cart trains and a fuel truck
  - rectangle: {center: [10.0, 31.0], size: [12, 1.6]}
  - rectangle: {center: [40.0, 3.0], size: [12, 1.6]}
  - rectangle: {center: [40.0, 32.0], size: [8, 2.5]}
start: [12.0, 6.0, 0.0]
goal: [45.0, 20.0, 0.0]
