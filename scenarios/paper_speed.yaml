# paper_speed: the "speed deliverance" geometry of Tong et al. 2023, section 5.2.1, verbatim.
#
# Paper: UAV at (150, 0), heading angle pi/2; intruder at (0, 150), heading angle 0;
# speeds 194 and 167 m/s; R = 1e4 m; speed change range [-28, 28] m/s, heading change
# range [-pi/4, pi/4]. No units are given for the positions; they are read as km here
# (in metres both aircraft would start 212 m apart, deep inside the 10 km zone).
# The paper gives no end points; the UAV's goal is 300 km along its initial track.
#
# Angle conversion (done once, here): the paper measures angles counter-clockwise from
# the x (east) axis; headings here are clockwise from north: heading = 90 - angle.
#   UAV      pi/2 -> heading   0 deg (north)
#   intruder 0    -> heading  90 deg (east)
#
# What this geometry actually gives (straight lines, computed with numpy):
#   closest approach 15.82 km at t = 826 s, i.e. NO CONFLICT with R = 10 km.
#   The paper's "speed change of 15.75 m/s" cannot be reproduced: nothing needs
#   resolving, the UAV flies straight to its goal and the run shows no manoeuvre.
# The intruder is scripted (it never avoids), as in the paper.
# Measured end to end (`uavsim run paper_speed`, commit b8639fd): no resolution;
# minimum separation 15.82 km at t = 826 s; goal reached at 1,545 s.
name: paper_speed
description: >-
  Tong et al. 2023 sec. 5.2.1 verbatim (positions read as km): no conflict,
  closest approach 15.8 km at t = 826 s.
seed: 521
duration_s: 1700
step_s: 0.5
separation: {horizontal_m: 10000}
uavs:
  - {id: uav, start_m: [150000, 0], alt_m: 3000, heading_deg: 0, speed_mps: 194,
     goal_m: [150000, 300000]}
intruders:
  - {id: intruder, start_m: [0, 150000], alt_m: 3000, heading_deg: 90, speed_mps: 167}
