# Task recover-step variant: crease's door step without the door ring check (before session 26):
# the paper's candidate farthest from the drum centre even when its open jaws land on the ring's
# face, and over_the_lip's nearest point from the front wherever it is (docs/05, section 7; test
# RecoveryPipeline.TheRingCheckTakesTheSheetUnderTheRingBelowItOrTurnsTheJaws).
crease: 1
name: task_recover_no_ring_check
description: the door step without the door ring check (crease's before session 26), planned for the Baxter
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
    plugin: farthest_from_drum_centre
    params: {avoid_ring: false}
  - id: fallback
    plugin: over_the_lip
    params: {approach_tilt: 60, jaws: along_lip, avoid_ring: false}
    fallback_for: select
  - id: execute
    plugin: grasp_waypoints
    params: {task: recovery, press_force: 5.0, depth_below_target: 0.04, push_along_axis: true}
