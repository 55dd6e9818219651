# Recovery as published (the paper, section IV): no fallback when no wrinkle path is found.
# Washing-machine recovery in the simulated world, judged: a cloth left hanging out of the drum,
# seen by the PicoFlexx model, the paper's perception (registration + difference map + the
# shared cues, paths and frames), the grasp farthest from the drum centre, then the judge pushes
# it in (success = more of the cloth inside the drum). `--input DIR` takes a folder of
# `crease sim --scene drum` scenes.
crease: 1
name: recovery_paper
description: the recovery pipeline on simulated machine scenes, each grasp judged in simulation
source:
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
  - id: judge
    plugin: grasp_judge
