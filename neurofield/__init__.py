"""neurofield: oscillatory neural fields for globally optimal path planning."""

__version__ = "0.1.0"
