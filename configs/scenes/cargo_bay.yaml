name: cargo_bay
description: "a confined aircraft bay: low ceiling, uneven floor, hand supports on frames (§6.1)"
robot: g1
generator: cargo_bay
