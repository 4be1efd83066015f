# ring8: eight UAVs on a circle of radius 25 km, 45 deg apart, each flying straight at
# the point opposite its start at 55 m/s (a fixed-wing UAV). Not from the paper.
#
# Unresolved, all eight would reach the centre together at t = 455 s: every one of the
# 28 pairs is in conflict (R = 5 km). Neighbours (45 deg apart) lose separation first,
# at t = 336 s, so their conflicts enter the 300 s look-ahead at t = 36 s; the opposite
# pairs (head-on, closing at 110 m/s) enter it at t = 109 s. Each UAV therefore has to
# resolve against the union of several cones at once, with the others manoeuvring too.
# The geometry is exactly symmetric: the first manoeuvres depend on the resolver's
# tie-break (identical for all eight if it is deterministic, e.g. a roundabout when
# all prefer right turns).
# Limits for a 55 m/s UAV: |dv| <= 10 m/s (the paper's 28 m/s is half this UAV's speed),
# |dheading| <= 45 deg. The straight-line flight to the goal takes 909 s; duration
# 1,300 s leaves room for the detours. The run's outcome (minimum separation, path
# stretch) is what this scenario measures; it is not asserted here.
# Measured end to end (`uavsim run ring8`, commit b8639fd): NOT resolved well. All
# eight first resolve at t = 35-36 s as predicted, but of 412 advisories 230 were
# "infeasible" (164 speed, 17 heading, 1 compound); the UAVs made detours of 4-42 km,
# only 2 of 8 reached their goals by t = 1,300 s, and two neighbour pairs lost
# separation late in the run (ring6/ring7 from t = 1,084 s, min 4.71 km; ring2/ring3
# from t = 1,271 s, min 3.40 km). About 245 s of wall time on a loaded 2-core machine.
name: ring8
description: >-
  Eight 55 m/s UAVs on a 25 km circle, each aimed at the opposite side; all 28 pairs
  conflict in the middle (R = 5 km).
seed: 8
duration_s: 1300
step_s: 0.5
separation: {horizontal_m: 5000, vertical_m: 304.8}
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
