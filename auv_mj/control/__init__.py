"""Reusable control objects of the paper: observer, backstepping law, probability gain, PID, gains.

Plain numpy objects, elementwise over any leading shape (scalar, per axis, per seed).
"""

from .backstepping import Backstepping
from .observer import HighGainObserver
from .pid import PID
from .probability_gain import ConstantP, PiecewiseLinearP, ProbabilityGain, RandomUniformP
from .synthesis import Gains, synthesise

__all__ = ["Backstepping", "HighGainObserver", "PID", "ConstantP", "PiecewiseLinearP",
           "ProbabilityGain", "RandomUniformP", "Gains", "synthesise"]
