# showcase_heading: an encounter in which the priority rule (speed -> heading -> compound,
# |dv| <= 28 m/s, |dheading| <= 45 deg, R = 10 km) really selects HEADING.
# Designed for this simulator; not from the paper.
#
# Geometry: nearly head-on. The UAV flies north at 194 m/s; a scripted intruder (it never
# avoids) flies south at 167 m/s on a track 2 km to the west: miss distance 2.0 km at
# t = 357 s. The conflict enters the 300 s look-ahead at t = 29.9 s, at a range of
# 118.1 km. At that moment, with margin 1.1 (11 km):
#   speed alone:   impossible (on a near head-on line a speed change hardly moves the
#                  miss distance; no |dv| <= 28 m/s clears 11 km);
#   heading alone: a right turn of 8.2 deg clears it (so HEADING is selected; the
#                  minimal turn is to the right, away from the intruder, as the rules
#                  of the air also ask).
# Expected run: the UAV turns right by about 8 deg around t = 30 s, passes, then flies
# direct to its goal. Ideal ADS-B. Checked in tests/scenarios/test_library.py.
# Measured end to end (`uavsim run showcase_heading`, commit b8639fd): one resolution at
# t = 30.0 s, heading, +8.1 deg; minimum separation 11.0 km; goal reached at 524.5 s.
name: showcase_heading
description: >-
  Near head-on (2 km offset); no speed change within 28 m/s helps, a right turn of
  about 8 deg does: the priority rule selects heading.
seed: 602
duration_s: 650
step_s: 0.5
separation: {horizontal_m: 10000}
detection: {lookahead_s: 300}
resolution: {dv_max_mps: 28, dheading_max_deg: 45, margin: 1.1}
uavs:
  - {id: uav, start_m: [0, 0], alt_m: 3000, heading_deg: 0, speed_mps: 194,
     goal_m: [0, 100000]}
intruders:
  - {id: oncoming, start_m: [-2000, 128900], alt_m: 3000, heading_deg: 180, speed_mps: 167}
