"""The walking-unit vibration model: parameters, similarity scaling, force laws, the assembled
24-DOF equations, and their integration.

* ``params``: the parameter schema (units in every key, provenance tags) and overrides;
* ``similarity``: Cauchy/Froude scaling of the parameter tree with its Π-group report;
* ``friction``, ``contact``: friction laws behind one registry, clearance contact with
  Hunt-Crossley / Lankarani-Nikravesh damping, Hertz line contact, three-body friction, pin-rack
  mesh stiffness with backlash;
* ``patch``: the Winkler contact-area integrals of a boot face under tilt (quadrilateral,
  polygonal, edge);
* ``system``: the equations in numpy (the reference), ``fast``: the same equations compiled
  with numba and the fixed-step integrators (classic RK4, exponential ETDRK4), ``preload``:
  the static equilibrium a run starts from, ``simulate``: one run with anti-aliased outputs.
"""

from shearer_doe.dynamics.params import load_parameters as load_parameters
from shearer_doe.dynamics.params import with_overrides as with_overrides
from shearer_doe.dynamics.similarity import scale_parameters as scale_parameters

__all__ = ["load_parameters", "scale_parameters", "with_overrides"]
