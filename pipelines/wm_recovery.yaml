# Washing-machine recovery (the paper, section IV): a cloth hangs out of the open drum door.
# Register the stored machine model (FPFH + SampleConsensusPrerejective, ICP), keep the points
# that differ from it, then the same cue maps, wrinkle paths and frames as bin picking
# (pipelines/common/), and grasp the candidate farthest from the drum centre.
# Default input: a simulated machine scene (PicoFlexx model); `crease run ... --input FILE|DIR`
# reads recordings, which need a model of *their* machine (docs/05-recover-a-hanging-cloth.md).
crease: 1
name: wm_recovery
description: push back the cloth left hanging out of the washing-machine drum
source:
  plugin: picoflexx
  params: {scene: drum, cloth: small_towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: drum_registration
    params: {model: sim_machine}
  - include: common/cues.yaml
    params:
      entropy: {threshold: 0.75}
  - include: common/wrinkle_grasps.yaml
  - id: select
    plugin: farthest_from_drum_centre
  # A hanging cloth with no wrinkle path (a smooth sheet) is still pushed: from its misplaced point
  # nearest the camera, in place of the selector (its result says `fallback`).
  - id: fallback
    plugin: nearest_to_camera
    fallback_for: select
