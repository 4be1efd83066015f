# The largest crowds of issue 11's published results, apart from the baseline campaign
# because each case takes minutes: BlueSky's SUPER rings of 20 and 32 UAVs and the
# densest steady-state traffic (400 per 10,000 km^2, ~43 UAVs in the air), every method
# with a perfect ADS-B channel and with 30 % loss + 0.5 s latency. Seed 1 and the same
# family parameters as baseline.yaml, so its traffic case is baseline's.
#   uavsim campaign scenarios/campaigns/large.yaml --out runs/large
# (resumable: the same command again goes on where it stopped). The families are listed
# cheapest first, so that a run stopped early has the smaller rings done.
name: large
seed: 1
families:
  - family: super
    label: super20
    sweep: {n: [20]}
  - family: traffic
    params: {area_km: 20, duration_s: 600}
    sweep: {density_per_10000_km2: [400]}
  - family: super
    label: super32
    sweep: {n: [32]}
methods: [none, paper, mvp, orca, cooperative]
channels:
  - {name: perfect}
  - {name: lossy, loss: 0.3, latency_s: 0.5}
