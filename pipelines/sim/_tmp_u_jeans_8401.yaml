# Washing-machine recovery in the simulated world, judged: a cloth left hanging out of the drum,
# seen by the PicoFlexx model, the paper's perception (registration + difference map + the
# shared cues, paths and frames), the grasp farthest from the drum centre, then the judge pushes
# it in (success = more of the cloth inside the drum). `--input DIR` takes a folder of
# `crease sim --scene drum` scenes.
crease: 1
name: sim_wm_recovery
description: the recovery pipeline on simulated machine scenes, each grasp judged in simulation
source:
  plugin: picoflexx
  params: {scene: drum, cloth: jeans, seed: 8401, frames: 1}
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
  # A hanging cloth with no wrinkle path (a smooth sheet) is still pushed: from its misplaced point
  # nearest the camera, in place of the selector (its result says `fallback`).
  - id: fallback
    plugin: nearest_to_camera
    fallback_for: select
  - id: judge
    plugin: grasp_judge
