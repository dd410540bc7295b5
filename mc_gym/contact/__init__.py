"""Contact physics (chapter §2): friction cones, wrench cones, stability regions.

Pure numpy/scipy/pycddlib: no robot model, no simulator. Gravity is -9.81 m/s²
along world z. Unless a call says otherwise, friction is the 4-sided inner pyramid
of eq. 20 with forces at every patch vertex.
"""

from mc_gym.contact.contact_patch import ContactPatch
from mc_gym.contact.contact_wrench_cone import contact_wrench_cone, wrench_span
from mc_gym.contact.friction_cone import (
    friction_cone_face,
    friction_cone_span,
    in_friction_cone,
    tangent_basis,
)
from mc_gym.contact.rectangle_wrench_cone import (
    CopStability,
    cop_stability,
    rectangle_wrench_cone,
    yaw_torque_bounds,
)
from mc_gym.contact.static_equilibrium import (
    StaticEquilibriumRegion,
    in_static_equilibrium,
    static_equilibrium_halfplanes,
    static_equilibrium_polygon,
)
from mc_gym.contact.support_areas import GRAVITY, com_acceleration_cone, zmp_support_area

__all__ = [
    "GRAVITY",
    "ContactPatch",
    "CopStability",
    "StaticEquilibriumRegion",
    "com_acceleration_cone",
    "contact_wrench_cone",
    "cop_stability",
    "friction_cone_face",
    "friction_cone_span",
    "in_friction_cone",
    "in_static_equilibrium",
    "rectangle_wrench_cone",
    "static_equilibrium_halfplanes",
    "static_equilibrium_polygon",
    "tangent_basis",
    "wrench_span",
    "yaw_torque_bounds",
    "zmp_support_area",
]
