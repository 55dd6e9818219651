# The loading loop of load_machine.yaml in the cell it had from session 26 to session 34: the
# machine 0.36 m ahead of the door camera, not 0.32 m, so the arm's loads reach 28-32 cm past the
# front instead of 32-36 cm. Everything else is load_machine.yaml's. Seeds 417-436: 5.05 grasps
# per episode against 5.00 at 0.32 m, 19/20 complete against 20/20; unseen 447-456: 5.00 against
# 4.80, 9/10 against 10/10 (docs/09, "A nearer machine still: 0.32 m").
#   crease task pipelines/tasks/load_machine_036.yaml --seed 417 --episodes 10
crease: 1
name: load_machine_036
description: bin -> washing machine, with recovery of hanging clothes; the machine 0.36 m ahead (the cell of sessions 26-34)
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
