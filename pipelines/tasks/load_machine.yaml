# The system's title task: load a washing machine from a bin of clothes. The Baxter grasps from
# the bin, carries the cloth to the open door and releases it in the drum, until the bin pipeline
# sees an empty bin; then it looks at the door and pushes in what is left hanging. Since session
# 30 the door step comes once, after the last load (before: after every load, as the paper;
# load_machine_door_each_load.yaml): a cloth left over the lip is carried in by the loads after it.
# Seeds 377-382 and 387-406: 5.00 grasps per episode against 5.35, fewer on 6
# seeds, more on none (docs/09, "The door step after the last load"); unseen 407-416: 5.30 against
# 5.50, fewer on 2, more on 1. On 417-436 it loses two episodes the old tree completes (420, 418:
# drapes pressed under the lower lip, where no door view sees them; docs/09, "The drapes under
# the lower lip"). A pick right after a
# slip presses 10 N into the pile before the jaws close (variants/pick_press10.yaml), not 2 N: the
# tips go down among the walls of the low wave that just slipped out (docs/09, "A firmer pick
# after a slip"). `--pipeline pick_firm=pipelines/tasks/pick.yaml` gives the tree without it.
# A spot where two bin picks of the episode slipped (within 3 cm of each other) goes to the
# pick's selector to avoid ({pick: {avoid_slip_spots: 0.03}}, highest_above_floor's avoid_points;
# since session 31): the bin looks the same after a slip, and the loop aimed at the same wave
# again (seed 415: five slips in a row within 11 mm, 9 grasps; with it 7). It fired on no other
# seed of 407-436; `avoid_slip_spots: 0` grasps there again (docs/09, "Where two picks slipped").
# The door step presses the hanging cloth onto the machine front before the jaws close
# (recover.yaml, here with the view check; the paper's light touch: --pipeline recover=pipelines/tasks/variants/recover_light.yaml).
# The load is the Baxter's own motion from its door pose, rehearsed for the deepest load it
# reaches with its forearm clear of the door ring, up to the 36 cm asked; `motion: scripted`
# moves the cloth without the arm. So the cell decides how deep a load goes: the machine stands
# 0.32 m ahead of the door camera with its opening 4 cm above the camera's height (since session
# 35; load_machine_036.yaml is the 0.36 m cell of sessions 26-34, load_machine_040.yaml the 0.40 m
# cell before it), and the arm loads 32-36 cm deep (28-32 at 0.36 m). Seeds 417-436: 5.00 grasps
# per episode and 20/20 complete against 5.05 and 19/20 at 0.36 m; unseen 447-456: 4.80 and 10/10
# against 5.00 and 9/10 (docs/09, "A nearer machine still: 0.32 m"). The 0.36 m cell on seeds
# 341-360, the same code: 5.20 grasps per episode (4.60 bin + 0.60 door) against 5.85 at 0.40 m
# (26-30 cm), fewer on 8 seeds, more on 3, 16/20 complete against 17/20 (every incomplete episode
# in either cell: a drape the door view does not see); with the door ring check, 5.05.
# docs/09, "The load on the arm", "A nearer, higher machine", "A nearer machine still" and "The
# door ring check and the nearer machine on 20 seeds".
# The door step looks with the difference map's view check (variants/recover_view_check.yaml:
# cloth lying flat on the front, seen along the camera's rays and by its reflectance; since
# session 27): 341-360 5.00 grasps, 17/20 complete, against 5.05 and 16/20 without it; unseen
# 361-370 4.50 and 10/10 against 4.40 and 9/10; 371-376 6.67 and 4/6 against 5.83 and 3/6 (seed
# 374: nine empty door grasps on jeans lying flat on the panel) (docs/09, "The view check in the loop").
# `--pipeline recover=pipelines/tasks/recover.yaml` gives the door step without it.
# Since session 32 the door step compares with a carved machine model (no mixed pixels under the
# lower lip) and, before it says nothing hangs, looks again from 6 cm under the door ring's lower
# edge (drum_registration under_lip_look), where drapes over the lip lie: seeds 417-436 16/20
# complete against 11/20, 5.35 grasps against 4.65 (docs/09, "The drapes under the lip, seen").
# Since session 33 the door step's front fallback turns its jaws to close along the door ring
# where, turned as the cloth's shape turns them, a finger would land on it (over_the_lip
# turn_along_ring): 417-436 19/20 complete against 16/20, 5.05 grasps against 5.35, no door
# grasp missed (docs/09, "The jaws along the ring"); variants/recover_view_check_unturned.yaml
# is the door step without it.
# A door step whose fallback target lies within 3 cm of a fallback door grasp of the episode that
# closed on nothing gives up instead of grasping (`gave_up` ends the door's repeat; since session
# 28): seed 374's flat jeans took 9 empty grasps, now 1 (13 -> 5 grasps); no other episode of
# 341-376 changes (docs/09, "A door grasp that closed on nothing"). `{recover: {give_up_within: 0}}`
# grasps again. A spot gets three door grasps (`tries_per_spot`, since session 35: seed 423 in the
# 0.32 m cell took six on a flap in the ring's bore; docs/09, "Tries per spot"). A firmer door retry after a door pinch slipped (`if: door_slipped`, then
# variants/recover_view_check_press10.yaml) changed no episode's grasps on the five of 341-396
# with a door slip, and is not in the tree (docs/09, "A firmer door retry after a door slip").
# Since session 36 the door step counts cloth lying in the door ring's bore (inside the opening,
# lower than the ring's face) as in the machine, as the episode's judge does: the door's glass
# bowl pushes it into the drum as the door closes (variants/recover_bore_inside.yaml,
# drum_registration bore_inside). On the 417-436 episodes that took door grasps it saves 6 (423:
# 8 -> 5, 430: 6 -> 5, 434: 6 -> 4) and changes no other; 4.70 grasps per episode against 5.00,
# 20/20 complete (docs/09, "Where the fingers land; the bore is inside"). For a machine whose
# door does not push the bore's cloth in: --pipeline recover=pipelines/tasks/variants/recover_view_check.yaml.
# Since session 37 a bin pick whose open fingers the view shows landing on cloth (the cloud under
# either pad less than 1 cm below the target) presses 10 N before the jaws close, not 2 N: the tips
# sink into the pile and the pads take the layers under the crest (variants/pick_press_landing.yaml,
# grasp_waypoints landing_press_force). The target is the paper's rule's; only the press changes.
# Re-judged on recorded picks whose fingers landed, 13 of 23 that failed at 2 N hold and none of 63
# that held slips; in the loop on unseen 472-486, 4.53 grasps per episode against 5.20, fewer on 6
# seeds, more on 1, all complete (docs/09, "Press where the fingers land").
# `--pipeline pick=pipelines/tasks/pick.yaml` gives the pick without it.
#   crease task pipelines/tasks/load_machine.yaml --episodes 10
crease: 1
name: load_machine
description: bin -> washing machine, with recovery of hanging clothes
world:
  bin: {clothes: [towel, small_towel, shirt, jeans]}
  machine: {door_distance: 0.32, door_below_camera: -0.04}   # the opening 0.32 m ahead of the door camera, 4 cm above it
  seed: 1
pipelines:
  pick: variants/pick_press_landing.yaml   # 10 N where the fingers land
  pick_firm: variants/pick_press10.yaml
  recover: variants/recover_bore_inside.yaml   # the view check, the bore's cloth inside
tree:
  sequence:
    - repeat:
        until: bin_empty
        max: 12
        do:
          sequence:
            - if: slipped               # the last pick's cloth slipped out of the jaws
              then: {pick: {pipeline: pick_firm, avoid_slip_spots: 0.03}}
              else: {pick: {avoid_slip_spots: 0.03}}   # perceive the bin, plan and execute a grasp and lift, away from where two picks slipped
            - load: {depth: 0.36, feed: 0.24}  # the arm carries it in, up to 36 cm and a 24 cm rise inside (as far as it reaches), releases
    - repeat:
        until: nothing_hangs or gave_up  # nothing out of place, or a door grasp closed on nothing there before
        max: 6
        do: recover                     # perceive the door, push the hanging part in
