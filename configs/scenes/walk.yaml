name: walk
description: "flat floor, goal 3 m ahead, optional box obstacles to walk around"
robot: g1
generator: walk
