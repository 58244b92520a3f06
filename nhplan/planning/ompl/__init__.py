"""OMPL behind nhplan's backend contract: the only folder of nhplan that imports ``ompl``.

Import :mod:`nhplan.planning.ompl.geometric` only when planning: it loads OMPL.
"""
