# super8: BlueSky's SUPER 8 synthetic conflict, 8 UAVs aimed at one point.
# GENERATED, do not edit by hand: `python -m scenarios.generate --library` writes it
# from scenarios.generate.super_conflict, and a test checks the file equals its output.
# Geometry of bluesky/stack/synthetic.py SUPER: a ring of 0.5 deg of latitude
# (55.66 km), aircraft i at 360 i / 8 deg from south towards east, heading for the
# centre at 200 kt CAS at FL200 (139.2 m/s TAS in the ISA); the goal of
# each is the antipode of its start. R = 5 NM, 1000 ft, look-ahead 300 s (BlueSky's
# defaults); |dv| <= 28 m/s, |dheading| <= 45 deg (the paper's). The duration is
# 1.3 times the straight crossing. Unresolved, every pair loses separation.
name: super8
description: 'BlueSky''s SUPER 8: 8 UAVs on a 55.66 km ring, all aimed at the centre
  at 200 kt CAS, FL200; R = 5 NM (generated).'
seed: 0
duration_s: 1040.0
step_s: 0.5
separation: {horizontal_m: 9260.0, vertical_m: 304.8}
detection: {lookahead_s: 300.0}
uavs:
- id: sup00
  start_m: [0.0, -55659.5]
  alt_m: 6096.0
  heading_deg: 0.0
  speed_mps: 139.2
  goal_m: [-0.0, 55659.5]
- id: sup01
  start_m: [39357.2, -39357.2]
  alt_m: 6096.0
  heading_deg: 315.0
  speed_mps: 139.2
  goal_m: [-39357.2, 39357.2]
- id: sup02
  start_m: [55659.5, -0.0]
  alt_m: 6096.0
  heading_deg: 270.0
  speed_mps: 139.2
  goal_m: [-55659.5, 0.0]
- id: sup03
  start_m: [39357.2, 39357.2]
  alt_m: 6096.0
  heading_deg: 225.0
  speed_mps: 139.2
  goal_m: [-39357.2, -39357.2]
- id: sup04
  start_m: [0.0, 55659.5]
  alt_m: 6096.0
  heading_deg: 180.0
  speed_mps: 139.2
  goal_m: [-0.0, -55659.5]
- id: sup05
  start_m: [-39357.2, 39357.2]
  alt_m: 6096.0
  heading_deg: 135.0
  speed_mps: 139.2
  goal_m: [39357.2, -39357.2]
- id: sup06
  start_m: [-55659.5, 0.0]
  alt_m: 6096.0
  heading_deg: 90.0
  speed_mps: 139.2
  goal_m: [55659.5, -0.0]
- id: sup07
  start_m: [-39357.2, -39357.2]
  alt_m: 6096.0
  heading_deg: 45.0
  speed_mps: 139.2
  goal_m: [39357.2, 39357.2]
