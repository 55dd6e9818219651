# Recovery suite variant: registration and difference map, then the region baseline `centroid`
# on the misplaced points (its "floor" is the machine front), no wrinkle cues.
crease: 1
name: recovery_centroid
description: washing-machine recovery with the centroid region baseline, judged in simulation
source:
  plugin: picoflexx
  params: {scene: drum, cloth: small_towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: drum_registration
    params: {model: sim_machine}
  - id: select
    plugin: centroid
  - id: judge
    plugin: grasp_judge
