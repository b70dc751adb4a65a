"""hsi_pin: vertical human-structure interaction on footbridges.

A predictive 7-segment sagittal gait model (Pinocchio inverse dynamics,
Fourier kinematics, minimum mechanical energy) walking across a modal beam.
"""

from .anthropometry import BodyParameters, body_parameters, to_urdf
from .errors import BridgeError, HsiPinError, ModelError, ScenarioError, SolverError
from .walker import Walker, default_urdf_path, load_walker

__version__ = "0.1.0"

__all__ = [
    "BodyParameters",
    "BridgeError",
    "HsiPinError",
    "ModelError",
    "ScenarioError",
    "SolverError",
    "Walker",
    "__version__",
    "body_parameters",
    "default_urdf_path",
    "load_walker",
    "to_urdf",
]
