# The paper's recovery experiment as #12 asks it to be shown: a cloth hanging out of the drum
# door, the camera drawn +-10 cm / +-15 deg around the observation pose (the machine placed
# relative to the robot accordingly), one push per scene executed by the Baxter's planner and
# controller and judged. The paper's selector beside the baseline, on the same 30 scenes.
crease_suite: 1
name: recovery_executed
description: >-
  One recovery push per scene, executed by the Baxter (grasp_waypoints planner, task-priority
  controller), judged along the planned jaw-tip path; 5 clothes x N trials. Success = more of the
  cloth ends inside the drum.
paper: "50 real recovery grasps, 10 per cloth: 0.82"
judge: judge
tasks:
  - name: recovery
    paper_success: 0.82
    clothes: [shirt, small_towel, towel, sweater, jeans]
    trials: 6
    first_seed: 8000
    source: {scene: drum}
    variants:
      - {name: paper, pipeline: ../variants/recovery_paper_execute.yaml}   # as published
      - {name: crease, pipeline: ../../sim/wm_recovery_execute.yaml}      # + the nearest misplaced point when no wrinkle path
      - {name: nearest_to_camera, pipeline: ../../sim/baseline_nearest_to_camera_execute.yaml}
