# load_machine.yaml, except that a pick right after a slip presses 10 N into the pile before the
# jaws close (pipelines/tasks/variants/pick_press10.yaml), not 2 N: a gripper that just closed on
# a sliver of a low wave tries again with the tips down among its walls, as a person pinches
# harder. The rest of the tree is the same. Measured: docs/09, "A firmer pick after a slip".
#   crease task pipelines/tasks/load_machine_firm_retry.yaml --episodes 10
crease: 1
name: load_machine_firm_retry
description: bin -> washing machine, with recovery of hanging clothes; a firmer pick after a slip
world:
  bin: {clothes: [towel, small_towel, shirt, jeans]}
  machine: true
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
        - load: {depth: 0.36, feed: 0.24}  # carry it 36 cm into the drum (as deep as it goes), rise 24 cm inside, release
        - repeat:
            until: nothing_hangs    # the recovery pipeline finds nothing out of place
            max: 3
            do: recover             # perceive the door, push the hanging part in
