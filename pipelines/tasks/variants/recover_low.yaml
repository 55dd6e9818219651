# Task recover-step variant: the light touch at the door (variants/recover_light.yaml, crease's
# door step until session 19) with the push going in over the lower lip, 10 cm under the drum axis (5 cm over the lip of the 15 cm opening), not
# up to the axis first. A hold on a flap over the lip, lifted to the axis in front of the door,
# can draw the cloth out over the lip (seed 347: 72% inside before, 15% as the jaws let go). In the
# loop (seeds 344, 346, 347) it kept more inside at release but took 6, 9, 8 grasps against 6, 7,
# 7: not better, a variant (docs/09, "The jaws open before the hand withdraws").
crease: 1
name: task_recover_low
description: the light touch at the door pushing in over the lower lip (10 cm under the drum axis), planned for the Baxter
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
    params: {task: recovery, press_force: 2.0, depth_below_target: 0.015, push_below_axis: 0.10}
