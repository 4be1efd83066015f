# The 1,000-encounter pairwise figure of issue 11: every method on the same 1,000
# generated UAV-UAV encounters, with a perfect ADS-B channel and with 30 % loss +
# 0.5 s latency (10,000 cases).
#   uavsim campaign scenarios/campaigns/pairwise1000.yaml --out runs/pairwise1000
# (resumable: the same command again goes on where it stopped). Seed 1 as in
# baseline.yaml, so its first 200 encounters are baseline's 200.
name: pairwise1000
seed: 1
families:
  - family: pairwise
    count: 1000
    params: {partner: uav}
methods: [none, paper, mvp, orca, cooperative]
channels:
  - {name: perfect}
  - {name: lossy, loss: 0.3, latency_s: 0.5}
