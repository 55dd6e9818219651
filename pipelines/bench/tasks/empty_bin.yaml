# The paper's experiment (b): empty a bin of 4 clothes, counting grasps (5.2 on average over
# 5 trials on the real robot). Each lifted cloth is put aside.
#   crease task pipelines/bench/tasks/empty_bin.yaml --episodes 10 [--pipeline pick=VARIANT.yaml]
crease: 1
name: empty_bin
description: grasps to empty a bin of 4 clothes
world:
  bin: {clothes: [towel, small_towel, shirt, jeans]}
  seed: 1
pipelines:
  pick: ../../tasks/pick.yaml
tree:
  repeat:
    until: bin_empty
    max: 12
    do:
      sequence:
        - pick
        - load                      # no machine: put it aside
