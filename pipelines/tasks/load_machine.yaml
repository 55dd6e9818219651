# The system's title task: load a washing machine from a bin of clothes. The Baxter grasps from
# the bin, carries the cloth to the open door and releases it in the drum, looks at the door and
# pushes in what is left hanging; until the bin pipeline sees an empty bin.
#   crease task pipelines/tasks/load_machine.yaml --episodes 10
crease: 1
name: load_machine
description: bin -> washing machine, with recovery of hanging clothes
world:
  bin: {clothes: [towel, small_towel, shirt, jeans]}
  machine: true
  seed: 1
pipelines:
  pick: pick.yaml
  recover: recover.yaml
tree:
  repeat:
    until: bin_empty
    max: 12
    do:
      sequence:
        - pick                      # perceive the bin, plan and execute a grasp and lift
        - load: {depth: 0.36, feed: 0.24}  # carry it 36 cm into the drum (as deep as it goes), rise 24 cm inside, release
        - repeat:
            until: nothing_hangs    # the recovery pipeline finds nothing out of place
            max: 3
            do: recover             # perceive the door, push the hanging part in
