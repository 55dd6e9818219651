# The paper's experiment (c): push a hanging cloth into the drum until it is fully in, counting
# grasps (small towel 1.8, big towel 3.2 on the real robot). insert_hanging_towel.yaml is the
# big towel.
#   crease task pipelines/bench/tasks/insert_hanging.yaml --episodes 10 [--pipeline recover=VARIANT.yaml]
crease: 1
name: insert_hanging_small_towel
description: grasps to insert a hanging small towel completely
world:
  machine: {hanging: small_towel}
  seed: 1
pipelines:
  recover: ../../tasks/recover.yaml
tree:
  repeat:
    until: nothing_hangs
    max: 6
    do: recover
