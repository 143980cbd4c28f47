"""hevo: evolution of hybrid robotic controllers, from simulation onto a real e-puck."""

from hevo.sim import jitopts as _jitopts  # noqa: F401  (sets the kernel cache before any kernel is compiled)

__version__ = "0.1.0"
