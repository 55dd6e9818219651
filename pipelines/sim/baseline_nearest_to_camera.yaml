# Recovery baseline for the judged benchmark: the same registration and difference map, then
# the misplaced point nearest the camera (`nearest_to_camera`), no wrinkle cues.
crease: 1
name: sim_baseline_nearest_to_camera
description: nearest-to-camera baseline on simulated machine scenes, judged
source:
  plugin: picoflexx
  params: {scene: drum, cloth: small_towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: drum_registration
    params: {model: sim_machine}
  - id: select
    plugin: nearest_to_camera
  - id: judge
    plugin: grasp_judge
