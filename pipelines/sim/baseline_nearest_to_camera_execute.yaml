# Recovery baseline, executed by the Baxter and judged: registration and difference map, the
# misplaced point nearest the camera, then the same planner and push as
# pipelines/sim/wm_recovery_execute.yaml.
crease: 1
name: sim_baseline_nearest_to_camera_execute
description: nearest-to-camera recovery baseline in simulation, judged, with the Baxter arm's trajectory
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
  - id: select
    plugin: nearest_to_camera
  - id: execute
    plugin: grasp_waypoints
    params: {task: recovery}
  - id: judge
    plugin: grasp_judge
