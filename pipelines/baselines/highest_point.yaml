# Baseline for benchmarks: bin segmentation, then the region-based 'highest_point' rule (no entropy map).
crease: 1
name: baseline_highest_point
description: bin picking with the highest_point baseline selector
source:
  plugin: synthetic_bin
stages:
  - id: segment
    plugin: bin
  - id: select
    plugin: highest_point
