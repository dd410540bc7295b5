name: car_ingress
description: "get into a car seat using the door frame and the steering wheel (Fig. 14)"
robot: g1
generator: car_ingress
# Robots the scenario refuses, and why (load_scene raises SceneError with the reason).
unsupported_robots:
  talos: >-
    the car is built to G1's size (the door frame's bar at 1.2 m, the roof at 1.25 m)
    and Talos stands 1.75 m: the search runs out of stances 1.66 m from the seat in 8-9
    s, and a car scaled by 1.3 found no plan in 120 s
