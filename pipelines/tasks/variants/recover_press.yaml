# Task recover-step variant: crease's door step (pipelines/tasks/recover.yaml) pressing the
# hanging cloth onto the machine front before the jaws close: the tips aim 4 cm past the target
# (not 1.5 cm) and stop at 5 N (not 2 N). A sheet hanging flat 1-3 cm off the panel has no fold
# for the jaws to close across; pressed against the panel, the closing pads buckle it into one
# and pinch it face-on (docs/09, "The door step: press the sheet on the panel").
crease: 1
name: task_recover_press
description: crease's door step pressing the cloth onto the machine front (5 N, 4 cm) before closing, planned for the Baxter
robot:
  plugin: baxter
sensor:
  plugin: picoflexx
  params: {scene: drum, cloth: small_towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: drum_registration
    params: {model: sim_machine}
  - include: ../../common/cues.yaml
    params:
      entropy: {threshold: 0.75}
  - include: ../../common/wrinkle_grasps.yaml
  - id: select
    plugin: farthest_from_drum_centre
  - id: fallback
    plugin: nearest_to_camera
    fallback_for: select
  - id: execute
    plugin: grasp_waypoints
    params: {task: recovery, press_force: 5.0, depth_below_target: 0.04}
