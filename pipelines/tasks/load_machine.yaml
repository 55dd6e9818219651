# The system's title task: load a washing machine from a bin of clothes. The Baxter grasps from
# the bin, carries the cloth to the open door and releases it in the drum, looks at the door and
# pushes in what is left hanging; until the bin pipeline sees an empty bin. A pick right after a
# slip presses 10 N into the pile before the jaws close (variants/pick_press10.yaml), not 2 N: the
# tips go down among the walls of the low wave that just slipped out (docs/09, "A firmer pick
# after a slip"). `--pipeline pick_firm=pipelines/tasks/pick.yaml` gives the tree without it.
# The door step presses the hanging cloth onto the machine front before the jaws close
# (recover.yaml; the paper's light touch: --pipeline recover=pipelines/tasks/variants/recover_light.yaml).
# The load is the Baxter's own motion from its door pose, rehearsed for the deepest load it
# reaches with its forearm clear of the door ring, up to the 36 cm asked; `motion: scripted`
# moves the cloth without the arm. So the cell decides how deep a load goes: the machine stands
# 0.40 m ahead of the door camera with its opening 4 cm above the camera's height, and the arm
# loads 26-30 cm deep with a 16 cm rise. Seeds 341-350: 5.00 grasps per episode (4.30 bin + 0.70
# door) against 6.30 with the machine 0.46 m ahead and 4 cm below (loads 18-22 cm) and 7.90 at
# 0.56 m (8-12 cm); unseen 351-360: 7.00 against 7.70, 8/10 complete against 5/10. 0.40 m
# and 4 cm below: the door step's grasps go low, into the ring.
# docs/09, "The load on the arm" and "A nearer, higher machine".
#   crease task pipelines/tasks/load_machine.yaml --episodes 10
crease: 1
name: load_machine
description: bin -> washing machine, with recovery of hanging clothes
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
