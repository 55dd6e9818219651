# load_machine.yaml's tree before session 30: the door is looked at after every load, and what
# hangs is pushed in before the next pick (the paper's order). Seeds 377-382 and 387-406: 5.35
# grasps per episode against the default's 5.00 (docs/09, "The door step after the last load").
#   crease task pipelines/tasks/load_machine_door_each_load.yaml --episodes 10
crease: 1
name: load_machine_door_each_load
description: bin -> washing machine, the door looked at after every load
world:
  bin: {clothes: [towel, small_towel, shirt, jeans]}
  machine: {door_distance: 0.36, door_below_camera: -0.04}   # the opening 0.36 m ahead of the door camera, 4 cm above it
  seed: 1
pipelines:
  pick: pick.yaml
  pick_firm: variants/pick_press10.yaml
  recover: variants/recover_view_check.yaml
tree:
  repeat:
    until: bin_empty
    max: 12
    do:
      sequence:
        - if: slipped               # the last pick's cloth slipped out of the jaws
          then: {pick: {pipeline: pick_firm}}
          else: pick                # perceive the bin, plan and execute a grasp and lift
        - load: {depth: 0.36, feed: 0.24}  # the arm carries it in, up to 36 cm and a 24 cm rise inside (as far as it reaches), releases
        - repeat:
            until: nothing_hangs or gave_up  # nothing out of place, or a door grasp closed on nothing there before
            max: 3
            do: recover             # perceive the door, push the hanging part in
