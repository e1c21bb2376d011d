"""Controllers: the :class:`Controller` protocol and :class:`TorqueCommand`, the paper's
sinusoidal feedforward and its sliding-window integral heading law (Section 6), and the laws
beyond the paper (PD on the period-mean heading, waypoints, a speed loop, torque noise)."""
from .base import Controller, SumOfControllers, TorqueCommand, ZeroTorque, observations_of
from .feedforward import SinusoidalFeedforward, sample_interpolating_derivatives
from .integral import ControlSample, HeadingReference, HermiteHistory, IntegralHeadingController
from .noise import TorqueNoise
from .pd import PDHeadingController, SaturatedHeading
from .schedule import MeanState, PeriodMeans, ReferenceSchedule
from .speed import SpeedLoopFeedforward
from .waypoints import WaypointController

__all__ = ["Controller", "TorqueCommand", "ZeroTorque", "SumOfControllers", "observations_of",
           "SinusoidalFeedforward", "sample_interpolating_derivatives", "ControlSample",
           "HeadingReference", "HermiteHistory", "IntegralHeadingController", "TorqueNoise",
           "PDHeadingController", "SaturatedHeading", "MeanState", "PeriodMeans",
           "ReferenceSchedule", "SpeedLoopFeedforward", "WaypointController"]
