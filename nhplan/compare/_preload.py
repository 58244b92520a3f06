"""Imported by the runner's fork server: everything a run needs, loaded once before any fork."""

from nhplan.compare.worker import preload

preload()
