# Wrinkle paths and their grasp frames (the paper, sections III-A/B), shared by both tasks.
stages:
  - id: paths
    plugin: supervoxel_spline
  - id: poses
    plugin: spline_frames
