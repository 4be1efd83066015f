# The first five crowds of converging.yaml (the same seed and family: the same cases)
# through a lossy ADS-B channel, 30 % loss and 0.5 s latency, for the method the README
# recommends (issue 15: the must-hold table's lossy columns, on crowds no rule was
# chosen on).
#   uavsim campaign scenarios/campaigns/converging_lossy.yaml --out runs/converging_lossy
name: converging_lossy
seed: 1
families:
  - family: converging
    count: 5
methods: [cooperative]
channels:
  - {name: lossy, loss: 0.3, latency_s: 0.5}
