# The paper's experiment (a), graspability: 5 clothes x 10 trials per task, one grasp each,
# judged in simulation. Every variant grasps in the same scenes (paired comparison).
crease_suite: 1
name: graspability
description: >-
  One grasp per scene, 5 clothes x N trials per task (bin picking; recovery of a cloth hanging
  out of the drum). Success = the judge's verdict (bin: the cloth leaves the bin and stays held;
  recovery: more of the cloth ends inside the drum).
paper: "100 real grasps, 10 per cloth and task: bin 0.70, recovery 0.82, overall 0.76"
judge: judge
tasks:
  - name: bin
    paper_success: 0.70
    clothes: [shirt, small_towel, towel, sweater, jeans]
    trials: 10
    first_seed: 7000
    source: {scene: bin}
    variants:
      - {name: paper, pipeline: ../variants/bin_paper.yaml}          # as published
      - {name: crease, pipeline: ../../sim/bin_picking.yaml}         # + the open jaws clear the bin walls
      - {name: highest_point, pipeline: ../variants/bin_highest_point.yaml}
      - {name: centroid, pipeline: ../variants/bin_centroid.yaml}
      - {name: farthest_from_border, pipeline: ../variants/bin_farthest_from_border.yaml}
      - {name: no_von_mises, pipeline: ../variants/bin_no_von_mises.yaml}
      - {name: no_convexity, pipeline: ../variants/bin_no_convexity.yaml}
  - name: recovery
    paper_success: 0.82
    clothes: [shirt, small_towel, towel, sweater, jeans]
    trials: 10
    first_seed: 8000
    source: {scene: drum}
    variants:
      - {name: paper, pipeline: ../variants/recovery_paper.yaml}      # as published
      - {name: crease, pipeline: ../../sim/wm_recovery.yaml}         # + the nearest misplaced point when no wrinkle path
      - {name: highest_point, pipeline: ../variants/recovery_highest_point.yaml}
      - {name: centroid, pipeline: ../variants/recovery_centroid.yaml}
      - {name: farthest_from_border, pipeline: ../variants/recovery_farthest_from_border.yaml}
      - {name: nearest_to_camera, pipeline: ../../sim/baseline_nearest_to_camera.yaml}
      - {name: no_von_mises, pipeline: ../variants/recovery_no_von_mises.yaml}
      - {name: no_convexity, pipeline: ../variants/recovery_no_convexity.yaml}
