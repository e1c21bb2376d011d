"""Controllers: the :class:`Controller` protocol and :class:`TorqueCommand`, the paper's
sinusoidal feedforward and its sliding-window integral heading law (Section 6)."""
from .base import Controller, SumOfControllers, TorqueCommand, ZeroTorque, observations_of
from .feedforward import SinusoidalFeedforward, sample_interpolating_derivatives
from .integral import ControlSample, HeadingReference, HermiteHistory, IntegralHeadingController

__all__ = ["Controller", "TorqueCommand", "ZeroTorque", "SumOfControllers", "observations_of",
           "SinusoidalFeedforward", "sample_interpolating_derivatives", "ControlSample",
           "HeadingReference", "HermiteHistory", "IntegralHeadingController"]
