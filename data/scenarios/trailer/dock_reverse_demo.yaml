# A semi-trailer reversed into a dock: the demo scenario of the Hybrid A* trailer script
# HybridAstarPlanner/hybrid_astar_with_trailer.py of github.com/zhm-real/MotionPlanning
# (commit 9fc2f5b65b5151791637af01296ac5f877ce9114), rewritten as an nhplan world.
# The script places point obstacles 1 m apart on these lines: y = 38 for -30 <= x <= 30 (the
# yard's far side), y = 23 for x <= -7 and x >= 7 (the yard's near side), x = -6 and x = 6 for
# 0 <= y <= 23 (the dock's walls) and y = 0 for -6 <= x <= 6 (its end): a dock 12 m wide and
# 23 m deep opening onto a 15 m deep yard.  Here the lines are the bounds (y = 0 and y = 38)
# and solid blocks beside the dock, which nothing reaches through 1 m gaps anyway; the yard
# stops at x = +-35 (the script extends its grid 5 m past the points).
# Start (18, 34) heading west, trailer in line; goal (0, 12) facing north, out of the dock,
# trailer in line 8 m behind, deep inside.  The script's vehicle is nhplan's truck-trailer
# preset (wheelbase 3.5, width 3, 4.5 m ahead of / 1 m behind the rear axle, max steer 0.6;
# trailer axle 8 m behind the hitch on the rear axle, body 1 m ahead to 9 m behind the hitch).
# It accepts a goal with the tractor exactly at the goal pose and the trailer within 3 degrees.
name: dock_reverse_demo
description: >-
  Reverse a semi-trailer into a 12 m wide, 23 m deep dock from 18 m to the side (the Hybrid A*
  trailer demo of zhm-real/MotionPlanning).
bounds: [-35, 0, 35, 38]
obstacles:
  - rectangle: {center: [-20.5, 11.5], size: [29, 23]}
  - rectangle: {center: [20.5, 11.5], size: [29, 23]}
start: [18.0, 34.0, 3.14159265358979]
goal: [0.0, 12.0, 1.5707963267949]
