# Recovery as published, executed by the Baxter: no fallback when no wrinkle path is found.
# Washing-machine recovery in simulation, judged, executed by the Baxter right arm: the
# grasp_waypoints planner (task: recovery) takes the hanging part, brings the jaw tips to the
# perceived drum axis in front of the opening and pushes along it to the perceived drum centre;
# the judge follows the planned jaw-tip path.
crease: 1
name: recovery_paper_execute
description: recovery in simulation, judged, with the Baxter arm's joint trajectory
# The arm (kinematics, gripper, observation pose, hand-eye) and the camera, as plugins.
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
    params: {avoid_ring: false}   # as published: no door ring check
  - id: execute
    plugin: grasp_waypoints
    params: {task: recovery}
  - id: judge
    plugin: grasp_judge
