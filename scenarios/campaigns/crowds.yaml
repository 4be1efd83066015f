# The crowds for the cooperative method after it became a steered hybrid reciprocal
# method (issue 15, 2026-12-16): BlueSky's SUPER rings up to 16 and steady-state
# traffic at three densities, with `none` as the baseline on the same cases, on a
# perfect ADS-B channel and with 30 % loss + 0.5 s latency. The geometries are the
# baseline campaign's (same seed, same families), so its other methods' cells stand.
#   uavsim campaign scenarios/campaigns/crowds.yaml --out runs/crowds
name: crowds
seed: 1
families:
  - family: super
    sweep: {n: [2, 4, 8, 16]}
  - family: traffic
    params: {area_km: 20, duration_s: 600}
    sweep: {density_per_10000_km2: [100, 200, 400]}
methods: [none, cooperative]
channels:
  - {name: perfect}
  - {name: lossy, loss: 0.3, latency_s: 0.5}
