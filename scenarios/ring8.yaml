# ring8: eight UAVs on a circle of radius 25 km, 45 deg apart, each flying straight at
# the point opposite its start at 55 m/s (a fixed-wing UAV). Not from the paper.
#
# Unresolved, all eight would reach the centre together at t = 455 s: every one of the
# 28 pairs is in conflict (R = 3 km). The neighbours' conflicts enter the 300 s
# look-ahead first, the opposite pairs (head-on, closing at 110 m/s) last, so each UAV
# resolves against the union of several cones at once, with the others manoeuvring
# too. The geometry is exactly symmetric: with right turns preferred, all eight turn
# right together (a roundabout).
# Limits for a 55 m/s UAV: |dv| <= 10 m/s (the paper's 28 m/s is half this UAV's speed),
# |dheading| <= 45 deg. Straight-line flight to the goal takes 909 s; duration 1,300 s.
# Measured (in process, `scenarios.inprocess`, which equals the lockstep run): each UAV
# makes one heading resolution (right turn) at the start, no loss of separation,
# minimum separation 5.73 km. With R = 2.5 km: the same, 4.27 km. With R = 5 km see
# ring8_dense.yaml (not resolved yet).
name: ring8
description: >-
  Eight 55 m/s UAVs on a 25 km circle, each aimed at the opposite side; all 28 pairs
  conflict in the middle (R = 3 km).
seed: 8
duration_s: 1300
step_s: 0.5
separation: {horizontal_m: 3000, vertical_m: 304.8}
detection: {lookahead_s: 300}
resolution: {dv_max_mps: 10, dheading_max_deg: 45}
uavs:
  - {id: ring0, start_m: [0, 25000], alt_m: 1000, heading_deg: 180, speed_mps: 55, goal_m: [0, -25000]}
  - {id: ring1, start_m: [17678, 17678], alt_m: 1000, heading_deg: 225, speed_mps: 55, goal_m: [-17678, -17678]}
  - {id: ring2, start_m: [25000, 0], alt_m: 1000, heading_deg: 270, speed_mps: 55, goal_m: [-25000, 0]}
  - {id: ring3, start_m: [17678, -17678], alt_m: 1000, heading_deg: 315, speed_mps: 55, goal_m: [-17678, 17678]}
  - {id: ring4, start_m: [0, -25000], alt_m: 1000, heading_deg: 0, speed_mps: 55, goal_m: [0, 25000]}
  - {id: ring5, start_m: [-17678, -17678], alt_m: 1000, heading_deg: 45, speed_mps: 55, goal_m: [17678, 17678]}
  - {id: ring6, start_m: [-25000, 0], alt_m: 1000, heading_deg: 90, speed_mps: 55, goal_m: [25000, 0]}
  - {id: ring7, start_m: [-17678, 17678], alt_m: 1000, heading_deg: 135, speed_mps: 55, goal_m: [17678, -17678]}
