name: ladder
description: "a vertical ladder with graspable rungs and a platform on top (HRP-2)"
robot: g1
generator: ladder
# Robots the scenario refuses, and why (load_scene raises SceneError with the reason).
unsupported_robots:
  talos: >-
    Talos' gripper cannot face down onto a rung (its wrist, arm_*_7_joint, turns at most
    0.7 rad): with 240 s of search none of some 1 600 hand adds onto the rungs solved, each
    stalling with the gripper's normal 0.89-0.96 rad from the rung's, so no stance grasps
    a rung
