# converging20: twenty UAVs and three scripted intruders in seeded converging airspace.
# Not from the paper. GENERATED, do not edit by hand: the case of the `converging` family
# (scenarios/families/converging.py) for numpy default_rng(20), through
# generate_converging20() in tests/scenarios/test_library.py; regenerate with
# `python tests/scenarios/test_library.py --write-converging20`, and a test checks
# that this file equals the generator's output.
#
# Twenty small fixed-wing UAVs (25-40 m/s) start on an annulus 8-10 km around the
# origin, at least 2 km apart, and fly to goals on the far side (opposite bearing
# +-40 deg), also 8-10 km out and 2 km apart, so their paths converge on the middle.
# R = 1 km, look-ahead 120 s, |dv| <= 8 m/s, |dheading| <= 45 deg, all at 150 m.
# Three scripted intruders cross the field and never avoid: 45 m/s straight across,
# 35 m/s along waypoints, 30 m/s slowing to 20 m/s at t = 200 s.
# Every UAV starts on a straight course to its goal; the straight flights take at most
# 661 s and the duration leaves 30 % for detours. Unresolved, on straight
# lines, 70 of the 190 UAV pairs and 11 of the 60 UAV-intruder pairs
# (intruders on their initial heading) would come closer than R. What the avoidance
# achieves is what this scenario measures; it is not asserted here.
# Measured (2026-12-15, `scenarios.inprocess.run_in_process`, which gives the
# distributed lockstep run's result): NOT resolved. 854 advisories (307
# "infeasible", 249 compound, 208 heading, 90 speed); 7 pairs lost separation
# (u02/u09, u02/x_straight, u04/u05, u04/u10, u04/u17, u06/u17, u07/u08), the
# closest at 114 m; 192 s of wall time in one process. The guidance of commit
# b8639fd gave 4 pairs (distributed run). Pairwise velocity obstacles in a crowd
# of twenty converging UAVs need a cooperative planner.
name: converging20
description: Twenty 25-40 m/s UAVs converging across a 20 km field with three scripted intruders; R = 1 km (seeded, generated).
seed: 20
duration_s: 860.0
step_s: 0.5
separation:
  horizontal_m: 1000.0
  vertical_m: 100.0
detection:
  lookahead_s: 120.0
resolution:
  dv_max_mps: 8.0
  dheading_max_deg: 45.0
uavs:
  - {id: u00, start_m: [8760.0, -1680.0], alt_m: 150.0, heading_deg: 281.7, speed_mps: 31.0, goal_m: [-8040.0, 1800.0]}
  - {id: u01, start_m: [3570.0, 7380.0], alt_m: 150.0, heading_deg: 214.3, speed_mps: 31.5, goal_m: [-6580.0, -7490.0]}
  - {id: u02, start_m: [-6590.0, -5440.0], alt_m: 150.0, heading_deg: 33.3, speed_mps: 26.0, goal_m: [2420.0, 8260.0]}
  - {id: u03, start_m: [-9010.0, 3400.0], alt_m: 150.0, heading_deg: 104.5, speed_mps: 26.5, goal_m: [7950.0, -990.0]}
  - {id: u04, start_m: [1850.0, -9050.0], alt_m: 150.0, heading_deg: 333.9, speed_mps: 35.5, goal_m: [-5950.0, 6890.0]}
  - {id: u05, start_m: [6910.0, 5380.0], alt_m: 150.0, heading_deg: 236.7, speed_mps: 35.5, goal_m: [-7480.0, -4080.0]}
  - {id: u06, start_m: [-1890.0, -8230.0], alt_m: 150.0, heading_deg: 356.2, speed_mps: 31.5, goal_m: [-3040.0, 9130.0]}
  - {id: u07, start_m: [-3700.0, -7250.0], alt_m: 150.0, heading_deg: 13.8, speed_mps: 33.0, goal_m: [510.0, 9850.0]}
  - {id: u08, start_m: [-6620.0, 6220.0], alt_m: 150.0, heading_deg: 148.4, speed_mps: 36.5, goal_m: [2890.0, -9210.0]}
  - {id: u09, start_m: [-8030.0, -3170.0], alt_m: 150.0, heading_deg: 72.8, speed_mps: 35.5, goal_m: [9700.0, 2320.0]}
  - {id: u10, start_m: [9650.0, 890.0], alt_m: 150.0, heading_deg: 260.8, speed_mps: 38.5, goal_m: [-8130.0, -1990.0]}
  - {id: u11, start_m: [1280.0, 8210.0], alt_m: 150.0, heading_deg: 186.9, speed_mps: 39.5, goal_m: [-810.0, -8960.0]}
  - {id: u12, start_m: [-8740.0, 1340.0], alt_m: 150.0, heading_deg: 106.8, speed_mps: 28.0, goal_m: [8500.0, -3860.0]}
  - {id: u13, start_m: [-4190.0, 7340.0], alt_m: 150.0, heading_deg: 148.8, speed_mps: 32.5, goal_m: [4540.0, -7070.0]}
  - {id: u14, start_m: [-1260.0, 8970.0], alt_m: 150.0, heading_deg: 191.2, speed_mps: 29.5, goal_m: [-4680.0, -8240.0]}
  - {id: u15, start_m: [6090.0, -6560.0], alt_m: 150.0, heading_deg: 304.4, speed_mps: 30.0, goal_m: [-9190.0, 3900.0]}
  - {id: u16, start_m: [-6190.0, -7450.0], alt_m: 150.0, heading_deg: 49.7, speed_mps: 36.5, goal_m: [7440.0, 4100.0]}
  - {id: u17, start_m: [8050.0, -4480.0], alt_m: 150.0, heading_deg: 301.9, speed_mps: 32.0, goal_m: [-7560.0, 5240.0]}
  - {id: u18, start_m: [8410.0, 2540.0], alt_m: 150.0, heading_deg: 262.3, speed_mps: 36.5, goal_m: [-9440.0, 140.0]}
  - {id: u19, start_m: [-430.0, -9940.0], alt_m: 150.0, heading_deg: 16.7, speed_mps: 34.5, goal_m: [4880.0, 7720.0]}
intruders:
  - {id: x_straight, start_m: [-12000.0, -2830.0], alt_m: 150.0, heading_deg: 90.0, speed_mps: 45.0}
  - {id: x_waypoints, start_m: [-920.0, -12000.0], alt_m: 150.0, heading_deg: 0.0, speed_mps: 35.0, waypoints_m: [[-920.0, -2000.0], [460.0, 2000.0], [460.0, 12000.0]]}
  - {id: x_slowing, start_m: [9000.0, 9000.0], alt_m: 150.0, heading_deg: 231.3, speed_mps: 30.0, speed_changes: [{t_s: 200.0, speed_mps: 20.0}]}
