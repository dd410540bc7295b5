name: ladder
description: "a vertical ladder with graspable rungs and a platform on top (HRP-2)"
robot: g1
generator: ladder
