# The converging crowds of converging.yaml at other sizes (issue 15's generalisation): the
# same field (radius 8-10 km, UAVs 2 km apart, three scripted intruders, R = 1 km) with
# 10 and with 25 UAVs (30 do not fit 2 km apart), three crowds each, `none`, `paper` and
# `cooperative`, a perfect ADS-B channel.
#   uavsim campaign scenarios/campaigns/converging_sizes.yaml --out runs/converging_sizes
name: converging_sizes
seed: 1
families:
  - family: converging
    count: 3
    sweep: {n: [10, 25]}
methods: [none, paper, cooperative]
channels:
  - {name: perfect}
