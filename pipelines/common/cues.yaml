# The cue maps and the entropy map, shared by the bin-picking and drum-recovery descriptors.
# Inputs by port name: cloud (source), plane + inside (the segmenter).
stages:
  - id: normals
    plugin: normals
  - id: curvature
    plugin: curvature
  - id: convexity
    plugin: convexity
  - id: wrinkledness
    plugin: wrinkledness
  - id: depth
    plugin: depth
  - id: entropy
    plugin: entropy_map
