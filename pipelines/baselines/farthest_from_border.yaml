# Baseline for benchmarks: bin segmentation, then the region-based 'farthest_from_border' rule (no entropy map).
crease: 1
name: baseline_farthest_from_border
description: bin picking with the farthest_from_border baseline selector
source:
  plugin: synthetic_bin
stages:
  - id: segment
    plugin: bin
  - id: select
    plugin: farthest_from_border
