# Baseline for benchmarks: bin segmentation, then the region-based 'centroid' rule (no entropy map).
crease: 1
name: baseline_centroid
description: bin picking with the centroid baseline selector
source:
  plugin: synthetic_bin
stages:
  - id: segment
    plugin: bin
  - id: select
    plugin: centroid
