# ring8_dense: ring8 with a 5 km protected radius: the stress case. Eight UAVs on a
# circle of radius 25 km, 45 deg apart, each flying straight at the point opposite its
# start at 55 m/s (a fixed-wing UAV). Not from the paper.
#
# Unresolved, all eight would reach the centre together at t = 455 s: every one of the
# 28 pairs is in conflict (R = 5 km). Neighbours (45 deg apart) lose separation first,
# at t = 336 s, so their conflicts enter the 300 s look-ahead at t = 36 s; the opposite
# pairs (head-on, closing at 110 m/s) enter it at t = 109 s. With R = 5 km the eight
# protected circles only fit round the centre on a ring of radius >= 6.5 km, and the
# 45 deg heading limit leaves little room.
# Limits for a 55 m/s UAV: |dv| <= 10 m/s, |dheading| <= 45 deg; duration 1,300 s.
# Measured (in process, `scenarios.inprocess`, which equals the lockstep run; commit
# 7d5f1db): NOT resolved. All eight turn right 45 deg at t = 35 s (a roundabout); when
# they turn back towards their goals, neighbours meet again and resolve against each
# other while both manoeuvre: 279 advisories, one neighbour pair (ring4/ring5) loses
# separation (minimum 3.38 km). This is the known limit of resolving each conflict as
# if the other UAV kept its course (the paper's assumption); `ring8` (R = 3 km) is the
# same ring at a density the method handles.
name: ring8_dense
description: >-
  ring8 with R = 5 km: the dense stress case (not resolved yet: one LoS pair).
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
