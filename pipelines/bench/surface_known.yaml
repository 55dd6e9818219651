# Known-answer check of `surface_statistics` (test SurfaceStatistics.KnownSurfaces): a camera
# looking straight down at a floor 1 m away (plane z = 1 in the camera frame), the surface under
# test cropped by a box, then normals and the statistics.
crease: 1
name: surface_known
description: surface statistics on a synthetic surface over a known floor
source:
  plugin: file
  params: {path: surface.pcd}
stages:
  - id: segment
    plugin: box
    params: {box_min: [-0.4, -0.3, 0.5], box_max: [0.4, 0.3, 0.99], plane: [0, 0, -1, 1], min_height: 0.03}
  - id: normals
    plugin: normals
  - id: surface
    plugin: surface_statistics
