# load_machine.yaml with the door step deferred: every cloth of the bin is loaded first, and the
# door is looked at once the bin is empty. A cloth left hanging over the lip may be carried in by
# the loads after it, so the recovery grasps it would have needed are not spent (docs/09, "The
# door step after the last load").
#   crease task pipelines/tasks/load_machine_defer.yaml --episodes 10
crease: 1
name: load_machine_defer
description: bin -> washing machine, every cloth loaded before the door is looked at
world:
  bin: {clothes: [towel, small_towel, shirt, jeans]}
  machine: {door_distance: 0.36, door_below_camera: -0.04}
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
            - if: slipped
              then: {pick: {pipeline: pick_firm}}
              else: pick
            - load: {depth: 0.36, feed: 0.24}
    - repeat:
        until: nothing_hangs or gave_up
        max: 6
        do: recover
