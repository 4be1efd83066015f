# paper_compound: the "compound deliverance" geometry of Tong et al. 2023, section 5.2.3,
# verbatim.
#
# Paper: UAV at (100, 0), heading angle pi/3; intruder at (0, 50), heading angle pi/8;
# speeds 194 and 167 m/s; R = 1e4 m. Positions are read as km (in metres the two would
# start 112 m apart, inside the 10 km zone). The paper gives no end points; the UAV's
# goal is 200 km along its initial track.
#
# Angle conversion (done once, here): heading clockwise from north = 90 - angle from x.
#   UAV      pi/3 -> heading 30 deg
#   intruder pi/8 -> heading 67.5 deg
#
# What this geometry actually gives (straight lines, computed with numpy):
#   range at t = 0 is 111.8 km; closest approach 63.5 km at t = 774 s: NO CONFLICT.
#   The paper's critical point (120.29, 89.82) lies on neither straight track, and its
#   compound resolution (+13.89 m/s, 31*pi/180 = 31 deg) cannot be reproduced: nothing
#   needs resolving, the UAV flies straight to its goal and the run shows no manoeuvre.
# The intruder is scripted (it never avoids), as in the paper.
# Measured end to end (`uavsim run paper_compound`, commit b8639fd): no resolution;
# minimum separation 63.50 km at t = 774 s; goal reached at 1,029.5 s.
name: paper_compound
description: >-
  Tong et al. 2023 sec. 5.2.3 verbatim (positions read as km): no conflict,
  closest approach 63.5 km at t = 774 s.
seed: 523
duration_s: 1200
step_s: 0.5
separation: {horizontal_m: 10000}
uavs:
  - {id: uav, start_m: [100000, 0], alt_m: 3000, heading_deg: 30, speed_mps: 194,
     goal_m: [200000, 173205]}
intruders:
  - {id: intruder, start_m: [0, 50000], alt_m: 3000, heading_deg: 67.5, speed_mps: 167}
