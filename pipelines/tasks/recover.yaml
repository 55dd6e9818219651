# The door step of a task: register the machine, find the cloth left hanging, select (the
# paper's rule; the misplaced point nearest the camera when the wrinkle pipeline finds no
# candidate) and plan the Baxter's push toward the perceived drum centre. No judge (see pick.yaml).
# One change from the paper's touch: the jaw tips press the hanging cloth onto the machine front
# before they close (4 cm past the target the camera sees, stopping at 5 N; not 1.5 cm and 2 N).
# The loop's loads leave flaps lying flat 1-3 cm off the panel, and a light touch closes in front
# of them on nothing. On seeds 341-360: 17 episodes of 20 complete against 16, and on the 16 that
# both completed 4 took fewer grasps, none more: 5.31 against 5.62 (docs/09, "The door press again");
# variants/recover_light.yaml is the light touch, for comparisons.
crease: 1
name: task_recover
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
  - include: ../common/cues.yaml
    params:
      entropy: {threshold: 0.75}
  - include: ../common/wrinkle_grasps.yaml
  - id: select
    plugin: farthest_from_drum_centre
  - id: fallback
    plugin: nearest_to_camera
    fallback_for: select
  - id: execute
    plugin: grasp_waypoints
    params: {task: recovery, press_force: 5.0, depth_below_target: 0.04}
