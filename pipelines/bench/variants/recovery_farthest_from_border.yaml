# Recovery suite variant: registration and difference map, then the region baseline `farthest_from_border`
# on the misplaced points (its "floor" is the machine front), no wrinkle cues.
crease: 1
name: recovery_farthest_from_border
description: washing-machine recovery with the farthest_from_border region baseline, judged in simulation
source:
  plugin: picoflexx
  params: {scene: drum, cloth: small_towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: drum_registration
    params: {model: sim_machine}
  - id: select
    plugin: farthest_from_border
  - id: judge
    plugin: grasp_judge
