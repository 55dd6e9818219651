# Task recover-step variant: crease's door step (variants/recover_view_check.yaml) with
# drum_registration's bore_inside (beyond the paper): cloth lying in the door ring's bore (inside
# the opening's radius, lower than the ring's face, which the model measures) is in the machine,
# not misplaced, as the loop's judge counts it (the door's glass bowl pushes it in). The door step
# then spends no grasps on a flap lying on the ring's lower lip (seed 423 in the 0.32 m cell: four),
# and what hangs over the lip outside the ring stays flagged (test
# DrumRegistration.ClothInTheDoorRingsBoreIsInsideWithBoreInside; docs/09, "The bore is inside").
crease: 1
name: task_recover_bore_inside
description: crease's door step with the view check, cloth in the door ring's bore counted inside, planned for the Baxter
robot:
  plugin: baxter
sensor:
  plugin: picoflexx
  params: {scene: drum, cloth: small_towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: drum_registration
    params: {model: sim_machine, view_threshold: 0.02, reflectance_contrast: 0.35, under_lip_look: 0.06, bore_inside: true}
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
    params: {task: recovery, press_force: 5.0, depth_below_target: 0.04, push_along_axis: true}
