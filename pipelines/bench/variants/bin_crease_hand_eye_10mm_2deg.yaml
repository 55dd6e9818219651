# Suite execution_noise: the crease bin pipeline (pipelines/sim/bin_picking.yaml), its grasp
# mapped to the world through a hand-eye transform off by 10mm and 2deg (#13 item 4).
crease: 1
name: bin_crease_hand_eye_10mm_2deg
description: the crease bin pipeline, judged with a hand-eye error of 10mm and 2deg (execution noise)
source:
  plugin: picoflexx
  params: {scene: bin, cloth: towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: bin
    # The simulated bin (0.50 x 0.38 m inside, 2 cm walls, 0.10 m from rim to floor): a side
    # that cloth hides is placed from the opposite one, and a floor that cloth covers from the rim.
    params: {bin_length: 0.54, bin_width: 0.42, bin_depth: 0.10}
  - include: ../../common/cues.yaml
    params:
      entropy: {threshold: 0.65}
  - include: ../../common/wrinkle_grasps.yaml
  - id: select
    plugin: highest_above_floor
  # A cloth with no wrinkle worth grasping (one thin cloth lying flat) is still grasped: at its
  # centroid (mid-cloth, clear of the walls), in place of the selector (its result says `fallback`).
  - id: fallback
    plugin: centroid
    fallback_for: select
  - id: judge
    plugin: grasp_judge
    params: {hand_eye_error: [0.010, 2.0]}
