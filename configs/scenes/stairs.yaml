name: stairs
description: "4-6 steps of random rise with a graspable handrail"
robot: g1
generator: stairs
