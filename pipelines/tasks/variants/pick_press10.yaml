# Task pick-step variant: crease's pick (pipelines/tasks/pick.yaml) pressing 10 N into the pile
# before the jaws close, not the default 2 N: the firm retry of load_machine.yaml, run on the
# pick right after a slip. The tips then sink to a few mm above the floor and take the walls
# of a low wave between the pads. On the 49 picks that followed a slip in the loop runs of seeds
# 311-330, re-judged: see docs/09 ("A firmer pick after a slip"). It does not pinch a towel lying
# folded flat (test GraspJudge.PressingHardDoesNotPinchATowelLyingFlat); judge validation at 10 N
# matches 2 N class for class except a flat single layer, 2/5 against 0/5.
crease: 1
name: task_pick_press10
description: crease's pick pressing 10 N before closing, planned for the Baxter
robot:
  plugin: baxter
sensor:
  plugin: picoflexx
  params: {scene: bin, cloth: towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: bin
    params: {bin_length: 0.54, bin_width: 0.42, bin_depth: 0.10}
  - include: ../../common/cues.yaml
    params:
      entropy: {threshold: 0.65}
  - include: ../../common/wrinkle_grasps.yaml
    params:
      poses: {sliding: ridge}
  - id: select
    plugin: highest_above_floor
  - id: fallback
    plugin: centroid
    fallback_for: select
  - id: execute
    plugin: grasp_waypoints
    params: {press_force: 10.0}
