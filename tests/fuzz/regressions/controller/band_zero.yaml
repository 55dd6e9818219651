# The task hierarchy of the grasp_waypoints planner (highest priority first), the paper's
# section V. Reorder, retune or drop tasks here; `type` names one of crease::control's tasks.
solver: {pinv_threshold: 0.0001, pinv_lambda: 0.0001, eta: 1.0}   # on X^T A X: singular values squared
tasks:
  - {type: joint_limits, band: 0, gain: 1.0}           # rad from each limit where it acts
  - {type: end_effector, position_gain: 2.0, orientation_gain: 2.0}
  - {type: elbow_height, min_height: 0.05, band: 0.10, gain: 1.0}   # m, base frame z
  - {type: manipulability, threshold: 0.02, band: 0.01, gain: 0.5}
  - {type: velocity_minimisation}
