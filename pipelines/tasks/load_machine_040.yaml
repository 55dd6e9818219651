# The loading loop of load_machine.yaml in the cell it had until session 26: the machine 0.40 m
# ahead of the door camera, not 0.36 m, so the arm's loads reach 26-30 cm past the front instead of
# 30-34 cm. Everything else is load_machine.yaml's. Seeds 341-360 (docs/09, "The door ring check
# and the nearer machine on 20 seeds"): 5.85 grasps per episode against 5.20 at 0.36 m (before the
# ring check), 17/20 complete against 16/20.
#   crease task pipelines/tasks/load_machine_040.yaml --seed 341 --episodes 10
crease: 1
name: load_machine_040
description: bin -> washing machine, with recovery of hanging clothes; the machine 0.40 m ahead (the cell until session 26)
world:
  bin: {clothes: [towel, small_towel, shirt, jeans]}
  machine: {door_distance: 0.40, door_below_camera: -0.04}   # the opening 0.40 m ahead of the door camera, 4 cm above it
  seed: 1
pipelines:
  pick: pick.yaml
  pick_firm: variants/pick_press10.yaml
  recover: recover.yaml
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
            until: nothing_hangs    # the recovery pipeline finds nothing out of place
            max: 3
            do: recover             # perceive the door, push the hanging part in
