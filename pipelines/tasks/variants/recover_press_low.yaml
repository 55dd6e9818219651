# Task recover-step variant: crease's door step pressing the hanging cloth onto the machine front
# before the jaws close (variants/recover_press.yaml: 5 N, the tips 4 cm past the target) and
# pushing it in over the lower lip, 10 cm under the drum axis (variants/recover_low.yaml), not up
# to the axis in front of the door first: a pressed grasp holds the flap, and lifted to the axis
# the held flap draws the cloth inside back out over the lip (docs/09, session 19).
crease: 1
name: task_recover_press_low
description: crease's door step pressing the cloth onto the machine front (5 N, 4 cm) and pushing it in over the lower lip, planned for the Baxter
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
    params: {task: recovery, press_force: 5.0, depth_below_target: 0.04, push_below_axis: 0.10}
