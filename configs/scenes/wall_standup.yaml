name: wall_standup
description: "stand up from sitting on the floor, a wall at hand (Fig. 16)"
robot: g1
generator: wall_standup
