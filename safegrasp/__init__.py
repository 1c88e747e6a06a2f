"""safegrasp: safe reinforcement learning of robot manipulation.

Importing the package registers the Gymnasium environments in ``ENV_IDS``.
"""

__version__ = "0.1.0"

from safegrasp.envs import ENV_IDS  # noqa: E402  (registers the environments)

__all__ = ["ENV_IDS", "__version__"]
