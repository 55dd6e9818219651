crease: 1
name: cues_only
description: bin segmentation and the cue maps (for inspecting the entropy map)
source:
  plugin: synthetic_bin
stages:
  - id: segment
    plugin: bin
  - include: common/cues.yaml
