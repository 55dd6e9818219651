# Execution noise (#13 item 4): the same bin scenes as graspability's bin task (seeds 7000-7409),
# the crease pipeline judged without and with a hand-eye error, so that simulated success can be
# set next to the paper's real figure (0.70), which had the real robot's calibration in it.
crease_suite: 1
name: execution_noise
description: >-
  One grasp per scene, 5 clothes x N bin scenes, the crease pipeline judged with a hand-eye
  transform off by 0, 5 mm and 1 deg, and 10 mm and 2 deg (a random direction per scene, the
  same for every variant).
paper: "50 real bin grasps, 10 per cloth: 0.70"
judge: judge
tasks:
  - name: bin
    paper_success: 0.70
    clothes: [shirt, small_towel, towel, sweater, jeans]
    trials: 10
    first_seed: 7000
    source: {scene: bin}
    variants:
      - {name: crease, pipeline: ../../sim/bin_picking.yaml}
      - {name: hand_eye_5mm_1deg, pipeline: ../variants/bin_crease_hand_eye_5mm_1deg.yaml}
      - {name: hand_eye_10mm_2deg, pipeline: ../variants/bin_crease_hand_eye_10mm_2deg.yaml}
