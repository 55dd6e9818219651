# The recovery task's perception on the real recording drum/hanging_1.pcd, which has no machine
# model: the hanging strip is cropped by a camera-frame box (x -0.05..0.04, y -0.12..0.17,
# z 0.20..0.42 m; the machine behind it lies at 0.5-0.7 m) against a reference plane at
# z = 0.45 m, then the shared cue, path and frame stages of pipelines/common/, and the candidate
# farthest in front of that plane. Run: crease run pipelines/hanging_strip.yaml --input .../hanging_1.pcd
crease: 1
name: hanging_strip
description: cue, path and pose stages on a hanging cloth cropped by a box (no machine model)
source:
  plugin: file
  params: {path: ../shared/data/picoflexx/drum/hanging_1.pcd}   # from the repository root, shared/ beside it
stages:
  - id: segment
    plugin: box
    params: {box_min: [-0.05, -0.12, 0.20], box_max: [0.04, 0.17, 0.42], plane: [0, 0, -1, 0.45]}
  - include: common/cues.yaml
    params:
      entropy: {threshold: 0.75}
  - include: common/wrinkle_grasps.yaml
  - id: select
    plugin: highest_above_floor
