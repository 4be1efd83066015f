# head_on: the simplest encounter, for integration tests and the README's quick start.
# Two UAVs 12 km apart fly exactly head-on at 40 m/s (closing at 80 m/s), each aimed at
# the other's start. Not from the paper.
#
# Unresolved they would collide at t = 150 s (miss distance 0). Protected zone R = 1 km;
# with a 120 s look-ahead the conflict enters the look-ahead at t = 17.5 s (range 10.6 km).
# Speed cannot resolve a head-on line, so both select HEADING; exactly head-on, the
# direction of each turn comes from the resolver's tie-break (right turns, if it follows
# the rules of the air; then the two turns add up). Small-UAV limits: |dv| <= 8 m/s,
# |dheading| <= 45 deg. The straight flight takes 300 s; duration 340 s.
# Measured end to end (`uavsim run head_on`, commit b8639fd): both resolve at t = 17.3 s
# and 17.4 s, heading, +11.9 deg each (right turns); minimum separation 2.11 km; both
# reach their goals at 303.8 s; about 35 s of wall time on 2 cores.
name: head_on
description: >-
  Two 40 m/s UAVs exactly head-on, 12 km apart, R = 1 km: both turn (heading strategy).
seed: 1
duration_s: 340
step_s: 0.1
separation: {horizontal_m: 1000, vertical_m: 100}
detection: {lookahead_s: 120}
resolution: {dv_max_mps: 8, dheading_max_deg: 45}
uavs:
  - {id: west, start_m: [-6000, 0], alt_m: 120, heading_deg: 90, speed_mps: 40, goal_m: [6000, 0]}
  - {id: east, start_m: [6000, 0], alt_m: 120, heading_deg: 270, speed_mps: 40, goal_m: [-6000, 0]}
