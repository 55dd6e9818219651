# Task recover-step variant: crease's door step (pipelines/tasks/recover.yaml: the press, 5 N, the
# tips 4 cm past the target) pushing the cloth in over the lower lip, 10 cm under the drum axis
# (as variants/recover_low.yaml), not up to the axis in front of the door first: lifted to the
# axis, a held flap can draw the cloth inside back out over the lip. In the loop on 341-360 it
# drew cloth out as often (5 of 21 door grasps against 4 of 29) and completed 16 episodes of 20
# against the press's 17: a variant (docs/09, "The door press again").
crease: 1
name: task_recover_press_low
description: crease's door step (the press) pushing the cloth in over the lower lip, planned for the Baxter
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
