name: tilted_spiral
description: "a circular staircase with steps tilted up to about 15 degrees (Fig. 18)"
robot: g1
generator: tilted_spiral
