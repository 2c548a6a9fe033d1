"""rankapp: teach an assistive robot how you like it to move, by ranking its trajectories."""

__version__ = "0.3.0"
