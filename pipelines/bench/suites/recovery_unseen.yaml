# A held-out set for recovery selectors: the same task as graspability's recovery, on seeds no
# session looked at before choosing a selector.
crease_suite: 1
name: recovery_unseen
description: >-
  Recovery graspability on a held-out set of hanging scenes (seeds 8500-8909; the recovery
  selectors were compared and tuned on graspability's 8000-8409), one grasp per scene, judged.
paper: "50 real recovery grasps, 10 per cloth: 0.82"
judge: judge
tasks:
  - name: recovery
    paper_success: 0.82
    clothes: [shirt, small_towel, towel, sweater, jeans]
    trials: 10
    first_seed: 8500
    source: {scene: drum}
    variants:
      - {name: paper, pipeline: ../variants/recovery_paper.yaml}
      - {name: crease, pipeline: ../../sim/wm_recovery.yaml}
      - {name: centroid, pipeline: ../variants/recovery_centroid.yaml}
      - {name: cloth_centroid, pipeline: ../variants/recovery_cloth_centroid.yaml}
