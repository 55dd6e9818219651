# Task recover-step variant: the loop's door step (recover_view_check.yaml) with the jaw tips
# pressing the hanging cloth onto the machine front up to 10 N before they close, not 5 N. Made
# for a door retry after a door pinch slipped (`if: door_slipped`, as the bin's pick_firm follows
# a bin slip; session 28). From scratch on the saved door views of three slipped door pinches it
# pushes two in; as the retry in the loop it changed no episode's grasps on the five of 341-396
# with a door slip, so the loop does not use it (docs/09, "A firmer door retry after a door slip").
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
