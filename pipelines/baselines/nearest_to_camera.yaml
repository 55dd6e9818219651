# Recovery baseline: registration and difference map, then the misplaced point nearest the camera.
crease: 1
name: baseline_nearest_to_camera
description: recovery baseline, the misplaced cloth point nearest the camera
source:
  plugin: picoflexx
  params: {scene: drum, cloth: small_towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: drum_registration
    params: {model: sim_machine}
  - id: select
    plugin: nearest_to_camera
