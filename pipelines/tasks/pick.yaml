# The bin step of a task: perceive the bin, select (the paper's rule, the centroid when no wrinkle
# is found) and plan the Baxter's grasp and lift. One change from the paper's frames: the jaws
# close across the local ridge crest where the frame's target sits on one (spline_frames
# `sliding: ridge`), not across the spline's tangent: a low wave on the last cloths runs askew to
# the path grown over it, and jaws closing along its crest pinch it edge-on and slip. In the loop
# on seeds 311-330 it took 5.75 grasps against 6.95, and completed 15 episodes of 20 against 12
# (docs/09; variants/pick_spline.yaml is the tangent, for comparisons). No judge: `crease task`
# executes the planned motion in its own world and hands the world it leaves to the next step.
crease: 1
name: task_pick
description: bin picking, planned for the Baxter (a task's pick step)
robot:
  plugin: baxter
sensor:
  plugin: picoflexx
  params: {scene: bin, cloth: towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: bin
    params: {bin_length: 0.54, bin_width: 0.42, bin_depth: 0.10}
  - include: ../common/cues.yaml
    params:
      entropy: {threshold: 0.65}
  - include: ../common/wrinkle_grasps.yaml
    params:
      poses: {sliding: ridge}
  - id: select
    plugin: highest_above_floor
  - id: fallback
    plugin: centroid
    fallback_for: select
  - id: execute
    plugin: grasp_waypoints
