"""nhplan's own kinodynamic planners: SST over batched propagation, Dubins/RS-curve RRTs.

:mod:`~nhplan.planning.kinodynamic.setup` resolves what every kinodynamic backend shares (the
model, the step, the goal test, the output integration); OMPL's control planners live in
:mod:`nhplan.planning.ompl.control`.
"""
