# The paper's bin picking exactly as published: bin_picking.yaml without crease's wall check
# (the highest candidate is taken even when the open jaws would land on the rim).
crease: 1
name: paper_as_published
description: bin picking as the paper publishes it (no wall check)
source:
  plugin: synthetic_bin
  params: {seed: 7}
stages:
  - id: segment
    plugin: bin
  - include: ../common/cues.yaml
    params:
      entropy: {threshold: 0.65}
  - include: ../common/wrinkle_grasps.yaml
  - id: select
    plugin: highest_above_floor
    params: {avoid_walls: false}
