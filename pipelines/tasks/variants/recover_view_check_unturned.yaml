# Task recover-step variant: crease's door step of session 32 (variants/recover_view_check.yaml
# with over_the_lip's `turn_along_ring: false`): a front grasp whose jaws, as the cloth's shape
# turns them, land on the door ring is not tried turned along the ring; the next point is. Kept to
# compare with (docs/09, "The jaws along the ring") and for the give-up test's known answer
# (tests/fixtures/tasks/door_gives_up.yaml).
crease: 1
name: task_recover_view_check_unturned
description: crease's door step of session 32 (the fallback's jaws not turned along the door ring), planned for the Baxter
robot:
  plugin: baxter
sensor:
  plugin: picoflexx
  params: {scene: drum, cloth: small_towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: drum_registration
    params: {model: sim_machine, view_threshold: 0.02, reflectance_contrast: 0.35, under_lip_look: 0.06}
  - include: ../../common/cues.yaml
    params:
      entropy: {threshold: 0.75}
  - include: ../../common/wrinkle_grasps.yaml
  - id: select
    plugin: farthest_from_drum_centre
  - id: fallback
    plugin: over_the_lip
    params: {approach_tilt: 60, jaws: along_lip, turn_along_ring: false}
    fallback_for: select
  - id: execute
    plugin: grasp_waypoints
    params: {task: recovery, press_force: 5.0, depth_below_target: 0.04, push_along_axis: true}
