"""PPO, PPO-Lagrangian (the paper's cPPO), PID-Lagrangian and CPO.

Nothing here knows the environment: any Gymnasium env that puts a cost in
``info["cost"]`` trains with these learners.
"""

from safegrasp.algos.buffer import RolloutBuffer, compute_gae
from safegrasp.algos.config import ALGOS, PPOConfig
from safegrasp.algos.cpo import CPO
from safegrasp.algos.lagrange import FrozenPenalty, Lagrange, PIDLagrange
from safegrasp.algos.networks import ActorCritic, GaussianActor
from safegrasp.algos.normalizer import NormalizedActor, RunningNormalizer
from safegrasp.algos.ppo import PPOLagrangian, policy_loss
from safegrasp.algos.registry import LEARNERS, Learner, make_learner

__all__ = [
    "ALGOS",
    "CPO",
    "LEARNERS",
    "Learner",
    "ActorCritic",
    "FrozenPenalty",
    "GaussianActor",
    "Lagrange",
    "NormalizedActor",
    "PIDLagrange",
    "PPOConfig",
    "PPOLagrangian",
    "RolloutBuffer",
    "RunningNormalizer",
    "compute_gae",
    "make_learner",
    "policy_loss",
]
