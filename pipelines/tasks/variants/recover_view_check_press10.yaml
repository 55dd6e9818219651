# Task recover-step variant: the loop's door step (recover_view_check.yaml) with the jaw tips
# pressing the hanging cloth onto the machine front up to 10 N before they close, not 5 N. The
# loop's door retry after a door pinch slipped (load_machine.yaml, `if: door_slipped`; since
# session 28), as the bin's pick_firm follows a bin slip: the jaws that closed on an edge-on sheet
# at 5 N close on a fold pressed out of it at 10 N (docs/09, "A firmer door grasp after a door slip").
crease: 1
name: task_recover_view_check_press10
description: crease's door step with the view check, pressing 10 N before the jaws close, planned for the Baxter
robot:
  plugin: baxter
sensor:
  plugin: picoflexx
  params: {scene: drum, cloth: small_towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: drum_registration
    params: {model: sim_machine, view_threshold: 0.02, reflectance_contrast: 0.35}
  - include: ../../common/cues.yaml
    params:
      entropy: {threshold: 0.75}
  - include: ../../common/wrinkle_grasps.yaml
  - id: select
    plugin: farthest_from_drum_centre
  - id: fallback
    plugin: over_the_lip
    params: {approach_tilt: 60, jaws: along_lip}
    fallback_for: select
  - id: execute
    plugin: grasp_waypoints
    params: {task: recovery, press_force: 10.0, depth_below_target: 0.04, push_along_axis: true}
