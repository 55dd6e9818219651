# load_machine.yaml with one change: a spot where two bin picks of the episode slipped (within
# 3 cm of each other: the firm retry slipped where the pick had) is passed to the pick's selector
# (highest_above_floor's avoid_points), whose candidates within 3 cm of it rank after the others.
# The bin looks the same after a slip, so the loop grasps the same wave again: seed 415, five
# slips in a row within 11 mm (docs/09, "Where two picks slipped").
#   crease task pipelines/tasks/load_machine_avoid_slip_spots.yaml --seed 415 --episodes 1
crease: 1
name: load_machine_avoid_slip_spots
description: bin -> washing machine, with recovery of hanging clothes
world:
  bin: {clothes: [towel, small_towel, shirt, jeans]}
  machine: {door_distance: 0.36, door_below_camera: -0.04}   # the opening 0.36 m ahead of the door camera, 4 cm above it
  seed: 1
pipelines:
  pick: pick.yaml
  pick_firm: variants/pick_press10.yaml
  recover: variants/recover_view_check.yaml
tree:
  sequence:
    - repeat:
        until: bin_empty
        max: 12
        do:
          sequence:
            - if: slipped               # the last pick's cloth slipped out of the jaws
              then: {pick: {pipeline: pick_firm, avoid_slip_spots: 0.03}}
              else: {pick: {avoid_slip_spots: 0.03}}   # perceive the bin, plan and execute a grasp and lift, away from where two picks slipped
            - load: {depth: 0.36, feed: 0.24}  # the arm carries it in, up to 36 cm and a 24 cm rise inside (as far as it reaches), releases
    - repeat:
        until: nothing_hangs or gave_up  # nothing out of place, or a door grasp closed on nothing there before
        max: 6
        do: recover                     # perceive the door, push the hanging part in
