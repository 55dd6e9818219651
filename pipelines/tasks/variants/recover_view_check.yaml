# Task recover-step variant: crease's door step with drum_registration's view check (session 26,
# beyond the paper): the aligned model as the camera sees it, pixel by pixel; on the front outside
# the door opening a point 2 cm nearer the camera than the model's surface along its ray, or on it
# with an intensity 35% off the model's reflectance, is misplaced too. For cloth that the height
# difference misses: hanging down the door ring's outer side, lying flat on the panel (docs/05,
# section 8; tests DrumRegistration.TheViewCheckSeesAClothLyingFlatUnderTheRing and
# TheViewCheckJoinsTheHeightTestsPixelsToItsBlobs). The loop's door step since session 27
# (load_machine.yaml; docs/09, "The view check in the loop"); recover.yaml, the single door
# pipeline, keeps the paper's height difference alone.
crease: 1
name: task_recover_view_check
description: crease's door step with the difference map's view check (cloth flat on the front), planned for the Baxter
robot:
  plugin: baxter
sensor:
  plugin: picoflexx
  params: {scene: drum, cloth: small_towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: drum_registration
    params: {model: sim_machine, view_threshold: 0.02, reflectance_contrast: 0.35, under_lip_look: 0.06}
  - include: ../../common/cues.yaml
    params:
      entropy: {threshold: 0.75}
  - include: ../../common/wrinkle_grasps.yaml
  - id: select
    plugin: farthest_from_drum_centre
  - id: fallback
    plugin: over_the_lip
    params: {approach_tilt: 60, jaws: along_lip}
    fallback_for: select
  - id: execute
    plugin: grasp_waypoints
    params: {task: recovery, press_force: 5.0, depth_below_target: 0.04, push_along_axis: true}
