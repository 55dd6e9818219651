crease: 1
name: segment_only
description: the bin segmenter alone (for debugging the segmentation)
source:
  plugin: synthetic_bin
stages:
  - id: segment
    plugin: bin
