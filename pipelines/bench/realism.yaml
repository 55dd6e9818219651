# Cloth surface statistics, measured the same way on real recordings and on simulated scenes
# (docs/simulation.md, "Realism"): the bin segmentation, normals, then tilt and relief
# percentiles over the cloth points.
#   crease run pipelines/bench/realism.yaml --input ../shared/data/picoflexx/bin --output out/realism_real
#   crease run pipelines/bench/realism.yaml --input out/sim_bins --output out/realism_sim
crease: 1
name: realism
description: cloth surface statistics (tilt, local relief) for sim-vs-real comparison
source:
  plugin: file
  params: {path: ../shared/data/picoflexx/bin}   # from the repository root
stages:
  - id: segment
    plugin: bin
  - id: normals
    plugin: normals
  - id: surface
    plugin: surface_statistics
