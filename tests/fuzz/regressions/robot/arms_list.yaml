name: r
base_frame: base
arms: [1, 2]
gripper: {}
