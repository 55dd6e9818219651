# Task recover-step variant (from pipelines/bench/variants/recovery_cloth_centroid.yaml), planned for the Baxter
# (no judge: `crease task` executes the push in its world). The paper's perception and wrinkle
# frames, the frame nearest the misplaced cloth's centroid; the centroid baseline when none is near.
crease: 1
name: task_recover_cloth_centroid
description: washing-machine recovery, the wrinkle frame nearest the misplaced cloth's centroid, planned for the Baxter
robot:
  plugin: baxter
sensor:
  plugin: picoflexx
  params: {scene: drum, cloth: small_towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: drum_registration
    params: {model: sim_machine}
  - include: ../../common/cues.yaml
    params:
      entropy: {threshold: 0.75}
  - include: ../../common/wrinkle_grasps.yaml
  - id: select
    plugin: nearest_to_cloth_centroid
  - id: fallback
    plugin: centroid
    fallback_for: select
  - id: execute
    plugin: grasp_waypoints
    params: {task: recovery}
