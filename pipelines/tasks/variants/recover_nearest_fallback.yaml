# Task recover-step variant: the door step before session 24, its fallback the misplaced point
# nearest the camera grasped from the front (nearest_to_camera), for comparisons with recover.yaml
# (over_the_lip). In the loop's 0.40 m cell its fallback closed on nothing 11 times on seeds
# 341-360, a finger on the door ring's face (docs/09, "Over the lip").
# The door step of a task: register the machine, find the cloth left hanging, select (the
# paper's rule; the misplaced point nearest the camera when the wrinkle pipeline finds no
# candidate) and plan the Baxter's push toward the perceived drum centre. No judge (see pick.yaml).
# One change from the paper's touch: the jaw tips press the hanging cloth onto the machine front
# before they close (4 cm past the target the camera sees, stopping at 5 N; not 1.5 cm and 2 N).
# The loop's loads leave flaps lying flat 1-3 cm off the panel, and a light touch closes in front
# of them on nothing. Chosen on seeds 341-350 in the machine of session 20: 6.10 grasps against
# 7.50, fewer on 5 seeds, more on none (docs/09, "The machine leaked"); that machine's lip had no
# friction (docs/09, "The lip was ice"), and the two have not been compared on the frictional lip,
# where loads leave far less out (door grasps 0.40 per episode on 341-350).
# variants/recover_light.yaml is the light touch, for comparisons.
crease: 1
name: task_recover_nearest_fallback
description: washing-machine recovery, planned for the Baxter (a task's recover step)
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
    params: {task: recovery, press_force: 5.0, depth_below_target: 0.04}
