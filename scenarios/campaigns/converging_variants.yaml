# The converging crowds of converging.yaml with another R, other speeds, and a lossy
# channel (issue 15's generalisation: "other sizes, radii, speeds and seeds"), for the
# method the README recommends. Three crowds per cell (the lossy cell: the first five
# crowds of converging.yaml, the same seed): a sample that shows whether the method
# holds, not a rate.
#   uavsim campaign scenarios/campaigns/converging_variants.yaml --out runs/converging_variants
name: converging_variants
seed: 1
families:
  - family: converging
    count: 3
    sweep: {separation_m: [500, 1500]}
  - family: converging
    count: 3
    sweep: {speed_mps: [[15, 25], [40, 55]]}
methods: [cooperative]
channels:
  - {name: perfect}
