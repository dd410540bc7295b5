name: crawl
description: "crawl on knees and forearms (or hands) under a low table"
robot: g1
generator: crawl
# Robots the scenario refuses, and why (load_scene raises SceneError with the reason).
unsupported_robots:
  talos: >-
    Talos has no all_fours start that IK-and-statics accepts on the rolling knee and
    forearm pads: every contact bearing at least the pads' least force, the solves stall
    with static equilibrium 3.5 % of m g and friction 2.2 % off, and refitted postures put
    the arms askew, the knees against each other or a joint past its margin
