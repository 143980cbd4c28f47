"""hevo: evolution of hybrid robotic controllers, from simulation onto a real e-puck."""

__version__ = "0.1.0"
