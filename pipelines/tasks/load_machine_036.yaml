# The loading loop of load_machine.yaml in a nearer cell: the machine 0.36 m ahead of the door
# camera, not 0.40 m, so the arm's loads reach 32 cm past the front instead of 26-30 cm (session
# 23: only a deeper load leaves less hanging out). Everything else is load_machine.yaml's. Measured
# on seeds 341-350 against the 0.40 m cell in docs/09 ("A nearer machine still"); not the default
# until unseen seeds say so.
#   crease task pipelines/tasks/load_machine_036.yaml --seed 341 --episodes 10
crease: 1
name: load_machine_036
description: bin -> washing machine, with recovery of hanging clothes; the machine 4 cm nearer (0.36 m)
world:
  bin: {clothes: [towel, small_towel, shirt, jeans]}
  machine: {door_distance: 0.36, door_below_camera: -0.04}   # the opening 0.36 m ahead of the door camera, 4 cm above it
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
