# Baxter (Rethink Robotics) in crease's robot description. Numbers from the baxter_description
# URDF and hardware specification (../shared/docs/hardware.md). Every joint rotates about its
# local z axis; origins are parent-to-child, xyz in m, rpy in rad (URDF convention).
name: baxter
base_frame: base
arms:
  right:
    mount: {xyz: [0.024645, -0.219645, 0.118588], rpy: [0, 0, -0.7854]}
    joints:
      - {name: right_s0, xyz: [0.055695, 0, 0.011038], rpy: [0, 0, 0], lower: -1.70168, upper: 1.70168, velocity: 2.5}
      - {name: right_s1, xyz: [0.069, 0, 0.27035], rpy: [-1.57079632679, 0, 0], lower: -2.147, upper: 1.047, velocity: 2.5}
      - {name: right_e0, xyz: [0.102, 0, 0], rpy: [1.57079632679, 0, 1.57079632679], lower: -3.05418, upper: 3.05418, velocity: 2.5}
      - {name: right_e1, xyz: [0.069, 0, 0.26242], rpy: [-1.57079632679, -1.57079632679, 0], lower: -0.05, upper: 2.618, velocity: 2.5}
      - {name: right_w0, xyz: [0.10359, 0, 0], rpy: [1.57079632679, 0, 1.57079632679], lower: -3.059, upper: 3.059, velocity: 5.0}
      - {name: right_w1, xyz: [0.01, 0, 0.2707], rpy: [-1.57079632679, -1.57079632679, 0], lower: -1.5708, upper: 2.094, velocity: 5.0}
      - {name: right_w2, xyz: [0.115975, 0, 0], rpy: [1.57079632679, 0, 1.57079632679], lower: -3.059, upper: 3.059, velocity: 5.0}
    elbow_joint: right_e1          # the elbow frame is this joint's origin
    tool: {xyz: [0, 0, 0.16355], rpy: [0, 0, 0]}   # w2 -> hand (0.11355) -> gripper endpoint (0.05)
  left:
    mount: {xyz: [0.024645, 0.219645, 0.118588], rpy: [0, 0, 0.7854]}
    joints:
      - {name: left_s0, xyz: [0.055695, 0, 0.011038], rpy: [0, 0, 0], lower: -1.70168, upper: 1.70168, velocity: 2.5}
      - {name: left_s1, xyz: [0.069, 0, 0.27035], rpy: [-1.57079632679, 0, 0], lower: -2.147, upper: 1.047, velocity: 2.5}
      - {name: left_e0, xyz: [0.102, 0, 0], rpy: [1.57079632679, 0, 1.57079632679], lower: -3.05418, upper: 3.05418, velocity: 2.5}
      - {name: left_e1, xyz: [0.069, 0, 0.26242], rpy: [-1.57079632679, -1.57079632679, 0], lower: -0.05, upper: 2.618, velocity: 2.5}
      - {name: left_w0, xyz: [0.10359, 0, 0], rpy: [1.57079632679, 0, 1.57079632679], lower: -3.059, upper: 3.059, velocity: 5.0}
      - {name: left_w1, xyz: [0.01, 0, 0.2707], rpy: [-1.57079632679, -1.57079632679, 0], lower: -1.5708, upper: 2.094, velocity: 5.0}
      - {name: left_w2, xyz: [0.115975, 0, 0], rpy: [1.57079632679, 0, 1.57079632679], lower: -3.059, upper: 3.059, velocity: 5.0}
    elbow_joint: left_e1
    tool: {xyz: [0, 0, 0.16355], rpy: [0, 0, 0]}
gripper:   # Rethink electric parallel gripper, narrow extended fingers (hardware.md)
  finger_length: 0.1127    # endpoint to jaw tips
  pad_width: 0.02          # along the sliding axis
  finger_thickness: 0.01   # along the closing axis
  open_gap: 0.07           # stroke ~41.7 mm per slot setting; the slot sets the range (hardware.md)
  closed_gap: 0.006
  closing_axis: y          # fingers close along the endpoint frame's y axis; z is the approach
