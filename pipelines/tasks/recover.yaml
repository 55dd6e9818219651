# The door step of a task: register the machine, find the cloth left hanging, select (the
# paper's rule; when the wrinkle pipeline finds no candidate, `over_the_lip`: cloth standing out
# of the door ring's bore at its point nearest the camera, else a flap lying in the bore grasped
# from inside the opening) and plan the Baxter's push toward the perceived drum centre, the hand
# turned to the drum axis for it. No judge (see pick.yaml). over_the_lip since session 24: on
# seeds 341-360, 5.85 grasps against 6.00 with the nearest-point fallback
# (variants/recover_nearest_fallback.yaml), 17/20 episodes complete against 16/20, fewer grasps on
# 1 seed, more on none (docs/09, "Over the lip").
# One change from the paper's touch: the jaw tips press the hanging cloth onto the machine front
# before they close (4 cm past the target the camera sees, stopping at 5 N; not 1.5 cm and 2 N).
# The loop's loads leave flaps lying flat 1-3 cm off the panel, and a light touch closes in front
# of them on nothing. Chosen on seeds 341-350 in the machine of session 20: 6.10 grasps against
# 7.50, fewer on 5 seeds, more on none (docs/09, "The machine leaked"); that machine's lip had no
# friction (docs/09, "The lip was ice"), and the two have not been compared on the frictional lip,
# where loads leave far less out (door grasps 0.40 per episode on 341-350).
# variants/recover_light.yaml is the light touch, for comparisons.
# The door ring check (session 26; both selectors' `avoid_ring`, on by default): a candidate
# whose open jaws would land on the door ring's face ranks last, and with nothing else the
# fallback stands in; the fallback's front grasp takes the nearest point whose jaws stay off the
# ring (docs/05, section 7). variants/recover_no_ring_check.yaml is the door step without it.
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
    plugin: over_the_lip
    params: {approach_tilt: 60, jaws: along_lip}
    fallback_for: select
  - id: execute
    plugin: grasp_waypoints
    params: {task: recovery, press_force: 5.0, depth_below_target: 0.04, push_along_axis: true}
