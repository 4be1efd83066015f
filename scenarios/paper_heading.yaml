# paper_heading: the "heading deliverance" geometry of Tong et al. 2023, section 5.2.2,
# verbatim.
#
# Paper: UAV at (0, 0), heading angle pi/4; intruder at (300, 300), heading angle 5pi/4;
# speeds 194 and 167 m/s; R = 1e4 m. Positions are read as km (in metres the two would
# start 424 m apart, inside the 10 km zone). The paper gives no end points; the UAV's
# goal is the intruder's start, (300 km, 300 km), reached after about 2,190 s.
#
# Angle conversion (done once, here): heading clockwise from north = 90 - angle from x.
#   UAV      pi/4  -> heading  45 deg
#   intruder 5pi/4 -> heading 225 deg      (exactly head-on)
#
# What this geometry actually gives (straight lines, computed with numpy):
#   range at t = 0 is 424.3 km; closest approach 0 m at t = 1,175 s (head-on collision);
#   loss of separation (10 km) would start at t = 1,147.5 s.
#   Speed alone can never resolve it: on a head-on line any speed keeps a miss distance
#   of 0. Minimal heading change that clears the 10 km cone:
#     resolved at t = 0 (424 km):                              2.5 deg
#     when the conflict enters the 300 s look-ahead (t_in = 300 s, range 118.3 km,
#     t = 847.5 s):                                            9.0 deg (9.9 deg with margin 1.1)
#     when t_cpa = 300 s (range 108.3 km):                     9.9 deg
#     the paper's 11*pi/90 = 22 deg is the minimal turn at range 48.8 km,
#     i.e. 135 s before the closest approach.
#   So with this simulator's defaults (look-ahead 300 s, margin 1.1) expect a heading
#   resolution of about 10 deg at t of about 850 s, not 22 deg. The tie between a left
#   and a right turn (exactly head-on) is broken by the resolver.
# The intruder is scripted (it never avoids), as in the paper.
# Measured end to end (`uavsim run paper_heading`, commit b8639fd): one resolution at
# t = 847.5 s, heading, +9.95 deg (a right turn); minimum separation 10.97 km at
# t = 1,175 s; goal reached at 2,192 s; about 35 s of wall time.
name: paper_heading
description: >-
  Tong et al. 2023 sec. 5.2.2 verbatim (positions read as km): exact head-on,
  about 10 deg heading change at the 300 s look-ahead (paper: 22 deg).
seed: 522
duration_s: 2400
step_s: 0.5
separation: {horizontal_m: 10000}
uavs:
  - {id: uav, start_m: [0, 0], alt_m: 3000, heading_deg: 45, speed_mps: 194,
     goal_m: [300000, 300000]}
intruders:
  - {id: intruder, start_m: [300000, 300000], alt_m: 3000, heading_deg: 225, speed_mps: 167}
