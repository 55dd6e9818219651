# Scaling benchmark: the bin-picking pipeline on the built-in procedural bin at 224x171, the same
# scenes (seeds 7-11) and field of view at every resolution. Run both in one command:
#   crease bench pipelines/bench/bin_224x171.yaml pipelines/bench/bin_640x480.yaml --repeat 5
crease: 1
name: bin_picking_224x171
description: bin picking on the procedural bin rendered at 224x171
source:
  plugin: synthetic_bin
  params: {seed: 7, frames: 5, width: 224, height: 171}
stages:
  - id: segment
    plugin: bin
  - include: ../common/cues.yaml
    params:
      entropy: {threshold: 0.65}
  - include: ../common/wrinkle_grasps.yaml
  - id: select
    plugin: highest_above_floor
  - id: fallback
    plugin: centroid
    fallback_for: select
