# Generalisation of the crowd methods (issue 15): ten converging crowds the methods were
# never tuned on, each the library's converging20 geometry (twenty UAVs, three scripted
# intruders, R = 1 km) drawn from another seed of the `converging` family, with `none`
# as the baseline on the same cases and a perfect ADS-B channel (the must-hold's).
#   uavsim campaign scenarios/campaigns/converging.yaml --out runs/converging
# 30 cases in 34 minutes on 2 cores (docs/campaigns/converging.md). Other sizes, radii and speeds:
# `uavsim generate --help` lists the family's parameters (a sweep over n, field_radius_m
# or speed_mps goes under `sweep:`).
name: converging
seed: 1
families:
  - family: converging
    count: 10
methods: [none, paper, cooperative]
channels:
  - {name: perfect}
