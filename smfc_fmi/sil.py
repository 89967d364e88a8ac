"""Software-in-the-loop entry points for users checking their own designs.

``sil_controller(plan, numeric)`` gives the compiled controller with the float64 reference in
lockstep (see :mod:`smfc_fmi.sim.sil`); ``c_type_reducer(method, numeric)`` the C type reducer
of c_runtime/ with the call signature of :func:`smfc_fmi.fuzzy.type_reduce`.
"""

from .sim.sil import Lockstep, SteppedController, reference_controller, sil_controller
from .sim.sil_tr import c_type_reducer

__all__ = ["Lockstep", "SteppedController", "c_type_reducer", "reference_controller", "sil_controller"]
