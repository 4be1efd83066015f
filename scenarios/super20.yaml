# super20: BlueSky's SUPER 20 synthetic conflict, 20 UAVs aimed at one point.
# GENERATED, do not edit by hand: `python -m scenarios.generate --library` writes it
# from scenarios.generate.super_conflict, and a test checks the file equals its output.
# Geometry of bluesky/stack/synthetic.py SUPER: a ring of 0.5 deg of latitude
# (55.66 km), aircraft i at 360 i / 20 deg from south towards east, heading for the
# centre at 200 kt CAS at FL200 (139.2 m/s TAS in the ISA); the goal of
# each is the antipode of its start. R = 5 NM, 1000 ft, look-ahead 300 s (BlueSky's
# defaults); |dv| <= 28 m/s, |dheading| <= 45 deg (the paper's). The duration is
# 1.3 times the straight crossing. Unresolved, every pair loses separation.
name: super20
description: 'BlueSky''s SUPER 20: 20 UAVs on a 55.66 km ring, all aimed at the centre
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
  start_m: [17199.7, -52935.3]
  alt_m: 6096.0
  heading_deg: 342.0
  speed_mps: 139.2
  goal_m: [-17199.7, 52935.3]
- id: sup02
  start_m: [32715.8, -45029.5]
  alt_m: 6096.0
  heading_deg: 324.0
  speed_mps: 139.2
  goal_m: [-32715.8, 45029.5]
- id: sup03
  start_m: [45029.5, -32715.8]
  alt_m: 6096.0
  heading_deg: 306.0
  speed_mps: 139.2
  goal_m: [-45029.5, 32715.8]
- id: sup04
  start_m: [52935.3, -17199.7]
  alt_m: 6096.0
  heading_deg: 288.0
  speed_mps: 139.2
  goal_m: [-52935.3, 17199.7]
- id: sup05
  start_m: [55659.5, -0.0]
  alt_m: 6096.0
  heading_deg: 270.0
  speed_mps: 139.2
  goal_m: [-55659.5, 0.0]
- id: sup06
  start_m: [52935.3, 17199.7]
  alt_m: 6096.0
  heading_deg: 252.0
  speed_mps: 139.2
  goal_m: [-52935.3, -17199.7]
- id: sup07
  start_m: [45029.5, 32715.8]
  alt_m: 6096.0
  heading_deg: 234.0
  speed_mps: 139.2
  goal_m: [-45029.5, -32715.8]
- id: sup08
  start_m: [32715.8, 45029.5]
  alt_m: 6096.0
  heading_deg: 216.0
  speed_mps: 139.2
  goal_m: [-32715.8, -45029.5]
- id: sup09
  start_m: [17199.7, 52935.3]
  alt_m: 6096.0
  heading_deg: 198.0
  speed_mps: 139.2
  goal_m: [-17199.7, -52935.3]
- id: sup10
  start_m: [0.0, 55659.5]
  alt_m: 6096.0
  heading_deg: 180.0
  speed_mps: 139.2
  goal_m: [-0.0, -55659.5]
- id: sup11
  start_m: [-17199.7, 52935.3]
  alt_m: 6096.0
  heading_deg: 162.0
  speed_mps: 139.2
  goal_m: [17199.7, -52935.3]
- id: sup12
  start_m: [-32715.8, 45029.5]
  alt_m: 6096.0
  heading_deg: 144.0
  speed_mps: 139.2
  goal_m: [32715.8, -45029.5]
- id: sup13
  start_m: [-45029.5, 32715.8]
  alt_m: 6096.0
  heading_deg: 126.0
  speed_mps: 139.2
  goal_m: [45029.5, -32715.8]
- id: sup14
  start_m: [-52935.3, 17199.7]
  alt_m: 6096.0
  heading_deg: 108.0
  speed_mps: 139.2
  goal_m: [52935.3, -17199.7]
- id: sup15
  start_m: [-55659.5, 0.0]
  alt_m: 6096.0
  heading_deg: 90.0
  speed_mps: 139.2
  goal_m: [55659.5, -0.0]
- id: sup16
  start_m: [-52935.3, -17199.7]
  alt_m: 6096.0
  heading_deg: 72.0
  speed_mps: 139.2
  goal_m: [52935.3, 17199.7]
- id: sup17
  start_m: [-45029.5, -32715.8]
  alt_m: 6096.0
  heading_deg: 54.0
  speed_mps: 139.2
  goal_m: [45029.5, 32715.8]
- id: sup18
  start_m: [-32715.8, -45029.5]
  alt_m: 6096.0
  heading_deg: 36.0
  speed_mps: 139.2
  goal_m: [32715.8, 45029.5]
- id: sup19
  start_m: [-17199.7, -52935.3]
  alt_m: 6096.0
  heading_deg: 18.0
  speed_mps: 139.2
  goal_m: [17199.7, 52935.3]
