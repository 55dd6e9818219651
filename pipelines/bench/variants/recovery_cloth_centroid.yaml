# Recovery suite variant (beyond the paper): the paper's perception and wrinkle frames, but the
# frame nearest the middle of the misplaced cloth instead of the one farthest from the drum
# centre; with no frame near the middle, the centroid region baseline grasps in its place.
crease: 1
name: recovery_cloth_centroid
description: washing-machine recovery, the wrinkle frame nearest the misplaced cloth's centroid, judged in simulation
source:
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
  - id: judge
    plugin: grasp_judge
