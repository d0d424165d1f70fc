"""The walking-unit vibration model: parameters, similarity scaling and force laws.

Built so far (issue #4 is open): the parameter tree with its units and provenance tags, the
similarity-scaling function that derives the 1:10 parameter set from the full-scale one, and
the force laws (friction laws behind one registry, clearance contact with Hunt-Crossley /
Lankarani-Nikravesh damping, Hertz line contact, three-body coal-powder friction, pin-rack mesh
stiffness with backlash), the assembled 24-DOF right-hand side (``system``) and a
``solve_ivp`` driver (``simulate``). Not yet: a compiled right-hand side and fixed-step
integrator (the numpy one costs ~0.6 ms per evaluation, about 190x slower than real time at
1:10), the static pre-load, the verification against closed forms and Radau on the full model,
and the ``simulate`` / ``run`` commands.
"""

from shearer_doe.dynamics.params import load_parameters as load_parameters
from shearer_doe.dynamics.params import with_overrides as with_overrides
from shearer_doe.dynamics.similarity import scale_parameters as scale_parameters

__all__ = ["load_parameters", "scale_parameters", "with_overrides"]
