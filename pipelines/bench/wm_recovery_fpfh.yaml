# Recovery with the paper's global step (FPFH + SampleConsensusPrerejective) from a cold start:
# the variant the plane_opening default is measured against.
crease: 1
name: wm_recovery_fpfh
description: recovery perception, judged, cold registration by FPFH + SampleConsensusPrerejective
source:
  plugin: picoflexx
  params: {scene: drum, cloth: small_towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: drum_registration
    params: {model: sim_machine, start: cold, global_method: fpfh_scp}
  - include: ../common/cues.yaml
    params:
      entropy: {threshold: 0.75}
  - include: ../common/wrinkle_grasps.yaml
  - id: select
    plugin: farthest_from_drum_centre
  - id: judge
    plugin: grasp_judge
