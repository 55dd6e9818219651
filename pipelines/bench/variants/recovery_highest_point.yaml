# Recovery suite variant: registration and difference map, then the region baseline `highest_point`
# on the misplaced points (its "floor" is the machine front), no wrinkle cues.
crease: 1
name: recovery_highest_point
description: washing-machine recovery with the highest_point region baseline, judged in simulation
source:
  plugin: picoflexx
  params: {scene: drum, cloth: small_towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: drum_registration
    params: {model: sim_machine}
  - id: select
    plugin: highest_point
  - id: judge
    plugin: grasp_judge
