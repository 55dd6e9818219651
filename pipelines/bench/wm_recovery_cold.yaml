# Recovery with every frame registered from a cold start (plane_opening global step + ICP), to
# measure the global step on scenes whose camera pose is known to the simulator.
crease: 1
name: wm_recovery_cold
description: recovery perception, judged, registration always from a cold start
source:
  plugin: picoflexx
  params: {scene: drum, cloth: small_towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: drum_registration
    params: {model: sim_machine, start: cold}
  - include: ../common/cues.yaml
    params:
      entropy: {threshold: 0.75}
  - include: ../common/wrinkle_grasps.yaml
  - id: select
    plugin: farthest_from_drum_centre
  - id: judge
    plugin: grasp_judge
