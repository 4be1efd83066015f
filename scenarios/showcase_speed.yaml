# showcase_speed: an encounter in which the priority rule (speed -> heading -> compound,
# |dv| <= 28 m/s, |dheading| <= 45 deg, R = 10 km) really selects SPEED.
# Designed for this simulator; not from the paper.
#
# Geometry: the UAV flies north at 194 m/s; a scripted intruder (it never avoids) crosses
# from west to east at 167 m/s, 90 deg to the UAV's track, and would pass AHEAD of the UAV
# with a miss distance of 6.97 km (closest approach at t = 358 s): a conflict.
# It enters the 300 s look-ahead (entry into the 10 km zone 300 s ahead) at t = 30.0 s,
# at a range of 84.25 km. At that moment, with margin 1.1 (11 km):
#   speed alone:   slowing by 17.9 m/s clears it (so SPEED is selected);
#   heading alone: 4.8 deg would also clear it, but speed comes first.
# Expected run: the UAV slows by about 18 m/s around t = 30 s, lets the intruder pass
# ahead, and then flies on to its goal. Ideal ADS-B (no loss, latency or noise), so the
# strategy is the geometry's, not the channel's. Checked in tests/scenarios/test_library.py.
# Measured end to end (`uavsim run showcase_speed`, commit b8639fd): one resolution at
# t = 30.5 s, speed, dv = -17.7 m/s; minimum separation 10.9 km; goal reached at 546 s.
name: showcase_speed
description: >-
  90 deg crossing, intruder passes ahead with a 7 km miss; slowing by about 18 m/s
  resolves it: the priority rule selects speed.
seed: 601
duration_s: 650
step_s: 0.5
separation: {horizontal_m: 10000}
detection: {lookahead_s: 300}
resolution: {dv_max_mps: 28, dheading_max_deg: 45, margin: 1.1}
uavs:
  - {id: uav, start_m: [0, 0], alt_m: 3000, heading_deg: 0, speed_mps: 194,
     goal_m: [0, 100000]}
intruders:
  - {id: crosser, start_m: [-54500, 74000], alt_m: 3000, heading_deg: 90, speed_mps: 167}
