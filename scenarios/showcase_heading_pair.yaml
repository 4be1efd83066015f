# showcase_heading_pair: the showcase_heading geometry with TWO cooperative UAVs; both
# run the full ADS-B -> UKF -> VO -> resolution chain and both manoeuvre.
# Designed for this simulator; not from the paper.
#
# Geometry: uav_a flies north at 194 m/s, uav_b south at 167 m/s on a track 2 km to the
# west: miss distance 2.0 km at t = 357 s. The conflict enters the 300 s look-ahead of
# both at t = 29.9 s (range 118.1 km). Each UAV, seeing the other's current velocity,
# with margin 1.1 (11 km):
#   uav_a: speed impossible; heading: right turn of 8.2 deg  -> HEADING
#   uav_b: speed impossible; heading: right turn of 9.5 deg  -> HEADING
# Both minimal turns are to the right (away from each other), so the two manoeuvres add
# up: if both turned instantly at t = 29.9 s the miss distance would be 20.0 km instead
# of 11 km (each resolves as if the other held its course). Ideal ADS-B.
# Checked in tests/scenarios/test_library.py.
# Measured end to end (`uavsim run showcase_heading_pair`, commit b8639fd): at t = 30.0 s
# uav_a heading +8.1 deg, uav_b heading +9.5 deg; minimum separation 18.7 km; goals
# reached at 524 s and 543 s.
name: showcase_heading_pair
description: >-
  Two cooperative UAVs nearly head-on (2 km offset): both select heading, both turn
  right.
seed: 603
duration_s: 650
step_s: 0.5
separation: {horizontal_m: 10000}
detection: {lookahead_s: 300}
resolution: {dv_max_mps: 28, dheading_max_deg: 45, margin: 1.1}
uavs:
  - {id: uav_a, start_m: [0, 0], alt_m: 3000, heading_deg: 0, speed_mps: 194,
     goal_m: [0, 100000]}
  - {id: uav_b, start_m: [-2000, 128900], alt_m: 3000, heading_deg: 180, speed_mps: 167,
     goal_m: [-2000, 40000]}
