"""Our ODE integrators, in the style of scipy.integrate's OdeSolver (see base.py). Nothing here
knows about brakes: a right-hand side is ``fun(t, y) -> dy/dt`` on float arrays, where ``y`` may
carry a leading batch axis (shape ``(m, n)``) when the problem is vectorised.

Methods (``METHODS``):

* ``rodas4``: Rosenbrock method of order 4(3), L-stable and stiffly accurate [HW96, Sec. IV.7],
  with a finite-difference Jacobian from one vectorised call; the default for stiff problems.
* ``dopri5``: Dormand-Prince 5(4) explicit pair with PI step control and 4th-order dense output
  [HNW93, Sec. II.4-II.6].
* ``rk4``: the classic fixed-step fourth-order Runge-Kutta method.

References
----------
[HNW93] E. Hairer, S. P. Norsett, G. Wanner, Solving Ordinary Differential Equations I, 2nd ed.,
    Springer 1993.
[HW96] E. Hairer, G. Wanner, Solving Ordinary Differential Equations II, 2nd ed., Springer 1996.
"""

from sehb_cli.ode.base import DenseOutput, OdeSolver
from sehb_cli.ode.ivp import METHODS, Event, OdeResult, solve
from sehb_cli.ode.rk import DOPRI5, RK4
from sehb_cli.ode.rosenbrock import RODAS4

__all__ = ["DOPRI5", "METHODS", "RK4", "RODAS4", "DenseOutput", "Event", "OdeResult", "OdeSolver", "solve"]
