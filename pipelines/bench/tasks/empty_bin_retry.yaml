# The loading loop's bin step alone: load_machine.yaml's pick tree (the firmer pick right after a
# slip) on the same bins, each lifted cloth put aside. The bin does not depend on the machine, so
# its grasps are the loop's bin grasps, seed for seed, in a quarter of the time (seeds 341 and 342:
# the same picks, outcome for outcome, as the loop's): compare pick variants here
# (--pipeline pick=... / pick_firm=...) before running the loop.
#   crease task pipelines/bench/tasks/empty_bin_retry.yaml --seed 341 --episodes 10
crease: 1
name: empty_bin_retry
description: grasps to empty a bin of 4 clothes, the loop's pick tree
world:
  bin: {clothes: [towel, small_towel, shirt, jeans]}
  seed: 1
pipelines:
  pick: ../../tasks/pick.yaml
  pick_firm: ../../tasks/variants/pick_press10.yaml
tree:
  repeat:
    until: bin_empty
    max: 12
    do:
      sequence:
        - if: slipped
          then: {pick: {pipeline: pick_firm}}
          else: pick
        - load
