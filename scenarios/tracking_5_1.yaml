# tracking_5_1: the track-prediction run of Tong et al. 2023, section 5.1.
#
# Paper: the tracked aircraft starts at (-100, -200) m (metres, as the paper says), is
# observed through the position (ME) field of its ADS-B messages, sampled every 1 s,
# 60 samples, Gaussian process and measurement noise; UKF and EKF predictions are
# compared (Figure 8, Table 1). The paper gives neither the aircraft's speed and
# turn, nor the noise levels: the values below are ours, chosen to give a clearly
# turning track (30 m/s, constant right turn of 3 deg/s: a half circle of radius
# 573 m in 60 s) and a measurable position error (25 m, 1 sigma, per axis).
# ADS-B here is the real squitter schedule (airborne position about twice a second),
# not a 1 s sample; the tracker is evaluated on what it receives.
#
# The target is a scripted intruder; the single UAV is only an observer, 30 km away and
# flying away from it, so there is no conflict (R = 1 km): the run produces the
# observer's track of the target (tracks.csv) for comparing tracker.filter = ukf / ekf /
# kf against truth. DESIGN.md notes that the paper's Table 1 is not internally
# consistent (its integrated error is smaller than its components) and that a UKF on
# a Cartesian turn model beats an EKF by about 5-25 %, not 50 %.
# Measured end to end (`uavsim run tracking_5_1`, commit b8639fd, UKF): horizontal
# position RMSE of the observer's track 14.0 m (max 43.6 m), velocity RMSE 0.42 m/s,
# 60 one-second samples. (`uavsim filters` runs the paper's UKF/EKF/KF comparison
# itself.)
name: tracking_5_1
description: >-
  Tong et al. 2023 sec. 5.1: a turning target from (-100, -200) m tracked for 60 s
  through noisy ADS-B by a distant observer UAV.
seed: 51
duration_s: 60
step_s: 0.1
separation: {horizontal_m: 1000, vertical_m: 100}
adsb: {position_noise_m: 25}
tracker: {filter: ukf}
uavs:
  - {id: observer, start_m: [0, -30000], alt_m: 120, heading_deg: 180, speed_mps: 30,
     goal_m: [0, -40000]}
intruders:
  - {id: target, start_m: [-100, -200], alt_m: 120, heading_deg: 90, speed_mps: 30,
     turn_rate_dps: 3.0}
