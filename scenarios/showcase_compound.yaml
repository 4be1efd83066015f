# showcase_compound: an encounter in which the priority rule (speed -> heading -> compound,
# |dv| <= 28 m/s, |dheading| <= 45 deg, R = 10 km) really selects COMPOUND.
# Designed for this simulator; not from the paper.
#
# Geometry: a late detection. The UAV flies north at 167 m/s; a faster scripted intruder
# (194 m/s, it never avoids) converges from the left on heading 60 deg (a 60 deg
# crossing) and is first heard at t = 0, when it is already 35.2 km away and only
# 140 s from loss of separation (miss distance 3.0 km at t = 193 s): the conflict is
# inside the 300 s look-ahead from the start, so it is resolved at t = 0.
# At t = 0, with margin 1.1 (11 km):
#   speed alone:   no |dv| <= 28 m/s clears it;
#   heading alone: needs 54.6 deg right or 55.7 deg left, beyond 45 deg;
#   compound:      works only by speeding up AND turning right:
#                  +10.2 m/s with 35.2 deg minimises the paper's cost
#                  0.4*|dv| + 0.6*tan|dh| (cost 4.49), +16.2 m/s with 21.2 deg the
#                  normalised cost; with the full 45 deg, any dv from +12.4 to +28 m/s
#                  works, and no left turn within 45 deg works at any dv.
# So COMPOUND is selected. The compound solutions form a narrow band (the paper-cost
# optimum sits at its tip), so the manoeuvre is tight. The strategy stays compound if
# the resolution comes up to 40 s later. Ideal ADS-B.
# Checked in tests/scenarios/test_library.py.
# Measured end to end (`uavsim run showcase_compound`, commit b8639fd): one resolution at
# t = 1.5 s, compound, +10.6 m/s and +35.3 deg; minimum separation 10.96 km at t = 402 s.
# On the resolved velocity the UAV flies nearly parallel to the intruder (relative speed
# about 80 m/s), so the closest approach comes late and the manoeuvre is held until
# about t = 480 s; the goal is reached at 805.5 s, hence the 900 s duration.
name: showcase_compound
description: >-
  Late detection of a faster intruder on a 60 deg crossing: neither 28 m/s nor 45 deg
  alone helps, speeding up and turning right together does: compound.
seed: 604
duration_s: 900
step_s: 0.5
separation: {horizontal_m: 10000}
detection: {lookahead_s: 300}
resolution: {dv_max_mps: 28, dheading_max_deg: 45, margin: 1.1}
uavs:
  - {id: uav, start_m: [0, 0], alt_m: 3000, heading_deg: 0, speed_mps: 167,
     goal_m: [0, 60000]}
intruders:
  - {id: converger, start_m: [-33500, 10700], alt_m: 3000, heading_deg: 60, speed_mps: 194}
