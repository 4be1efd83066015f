# Steady-state traffic at three densities with several seeds per density, so that the
# traffic cells of the published results are intervals, not single examples (issue 11):
# every method, a perfect ADS-B channel and 30 % loss + 0.5 s latency. Seed 1 and the
# family parameters of baseline.yaml, so index 0 of each density is baseline's case.
#   uavsim campaign scenarios/campaigns/traffic.yaml --out runs/traffic
# (resumable). The densest point has fewer cases: each takes minutes.
name: traffic
seed: 1
families:
  - family: traffic
    count: 5
    params: {area_km: 20, duration_s: 600}
    sweep: {density_per_10000_km2: [100, 200]}
  - family: traffic
    count: 2
    params: {area_km: 20, duration_s: 600}
    sweep: {density_per_10000_km2: [400]}
methods: [none, paper, mvp, orca, cooperative]
channels:
  - {name: perfect}
  - {name: lossy, loss: 0.3, latency_s: 0.5}
