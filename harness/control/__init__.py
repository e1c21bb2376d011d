"""Controllers: the :class:`Controller` protocol and :class:`TorqueCommand`, the paper's
sinusoidal feedforward and its sliding-window integral heading law (Section 6), and the laws
beyond the paper (PD on the period-mean heading); every built-in law of the scenario format
(waypoints, the speed loop and torque noise included) runs in the controller FMU's C core
through :class:`~harness.control.core.ControllerCore`."""
from .base import Controller, SumOfControllers, TorqueCommand, ZeroTorque, observations_of
from .feedforward import SinusoidalFeedforward, sample_interpolating_derivatives
from .integral import HeadingReference, IntegralHeadingController
from .pd import PDHeadingController, SaturatedHeading
from .schedule import HermiteHistory, MeanState, PeriodMeans, ReferenceSchedule
from .core import ControllerCore

__all__ = ["Controller", "TorqueCommand", "ZeroTorque", "SumOfControllers", "observations_of",
           "SinusoidalFeedforward", "sample_interpolating_derivatives",
           "HeadingReference", "HermiteHistory", "IntegralHeadingController", "ControllerCore",
           "PDHeadingController", "SaturatedHeading", "MeanState", "PeriodMeans",
           "ReferenceSchedule"]
