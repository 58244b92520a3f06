"""Car dynamics for kinodynamic planning: models, batched integrators, propagation, linearization.

A model is a callable ``f(x, u) -> xdot`` over arrays with named states and controls and control
bounds (:mod:`~nhplan.dynamics.models`); integrators step many states at once
(:mod:`~nhplan.dynamics.integrators`); :func:`propagate_while_valid` integrates many controls
and checks every step with one batched validity call (:mod:`~nhplan.dynamics.propagate`);
:func:`linearize` and :func:`discretize` give ``(A, B)`` for LQR
(:mod:`~nhplan.dynamics.linearize`).

Examples
--------
>>> from nhplan.dynamics import KinematicCar, integrate
>>> car = KinematicCar(wheelbase=2.5, max_steer=0.6, v_min=-2.0, v_max=2.0)
>>> integrate(car, [0.0, 0.0, 0.0], [1.0, 0.0], duration=2.0, dt=0.5).final.tolist()
[2.0, 0.0, 0.0]
"""

from nhplan.dynamics.integrators import (
    INTEGRATORS,
    Integration,
    Integrator,
    euler_step,
    exact_arc,
    exact_flow,
    exact_step,
    get_integrator,
    integrate,
    rk4_step,
    semi_implicit_euler_step,
    verlet_step,
)
from nhplan.dynamics.linearize import discretize, finite_difference_jacobians, linearize
from nhplan.dynamics.models import (
    DifferentiableModel,
    DynamicsModel,
    KinematicCar,
    SecondOrderCar,
    check_controls,
    check_states,
)
from nhplan.dynamics.propagate import (
    Propagation,
    StateValidityChecker,
    max_step_length,
    propagate_while_valid,
)

__all__ = [
    "INTEGRATORS",
    "DifferentiableModel",
    "DynamicsModel",
    "Integration",
    "Integrator",
    "KinematicCar",
    "Propagation",
    "SecondOrderCar",
    "StateValidityChecker",
    "check_controls",
    "check_states",
    "discretize",
    "euler_step",
    "exact_arc",
    "exact_flow",
    "exact_step",
    "finite_difference_jacobians",
    "get_integrator",
    "integrate",
    "linearize",
    "max_step_length",
    "propagate_while_valid",
    "rk4_step",
    "semi_implicit_euler_step",
    "verlet_step",
]
