name: stepping_stones
description: "random patches, sizes, tilts and gaps between two platforms"
robot: g1
generator: stepping_stones
