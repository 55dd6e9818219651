# Task recover-step variant: the paper's light touch at the door (crease's door step until session
# 19): the jaw tips aim 1.5 cm past the target and stop at 2 N, where pipelines/tasks/recover.yaml
# presses 4 cm and 5 N. On flat flaps they close in front of the sheet on nothing (docs/09, "The
# door press again"; test RecoveryPipeline.PressingAFlatFlapOnThePanelPinchesItWhereALightTouchClosesOnNothing).
crease: 1
name: task_recover_light
description: the paper's light touch at the door (2 N, 1.5 cm past the target), planned for the Baxter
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
  - id: fallback
    plugin: nearest_to_camera
    fallback_for: select
  - id: execute
    plugin: grasp_waypoints
    params: {task: recovery, press_force: 2.0, depth_below_target: 0.015}
