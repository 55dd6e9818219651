# Task pick-step variant, a measuring instrument (reads the simulator's truth; no robot could run
# it): crease's pick pressing 10 N (the firm retry after a slip) with cloth_outline_oracle after the selector, which puts first the
# candidates within 2 cm of another cloth's visible region (at most 2 cm lower than the selector's
# choice), what a colour camera telling the clothes apart would show. Picks there lifted two clothes
# at once 12 times in 43 against 2 in 202 (docs/09, "What a colour camera could show"): a loop run
# with it says what that cue is worth before a colour camera is built.
crease: 1
name: task_pick_press10_oracle_outline
description: crease's firm pick, candidates next to another cloth's outline first, by the simulator's truth (measurement only)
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
  - id: oracle
    plugin: cloth_outline_oracle
  - id: execute
    plugin: grasp_waypoints
    params: {press_force: 10.0}
