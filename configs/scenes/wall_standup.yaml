name: wall_standup
description: "stand up from sitting on the floor, a wall at hand (Fig. 16)"
robot: g1
generator: wall_standup
# Robots the scenario refuses, and why (load_scene raises SceneError with the reason).
unsupported_robots:
  talos: >-
    Talos cannot sit on the floor with its feet flat (its hips flex to at most 120 deg,
    leg_*_3_joint >= -2.095 rad): IK-and-statics from seated guesses leaves the soles
    7 cm off the floor, so there is no 'sit' posture to start from
