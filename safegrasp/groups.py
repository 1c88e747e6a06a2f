"""Three of a training run's option groups: how it uses the machine
(:class:`RuntimeConfig`, ``TrainConfig.runtime``), its behaviour cloning
(:class:`DemosConfig`, ``TrainConfig.demos``) and how its final policy is chosen
(:class:`SelectConfig`, ``TrainConfig.select``). Validated when built; a wrong value
names the field and what is allowed."""

from __future__ import annotations

from dataclasses import dataclass

from safegrasp.files import FileOnly

VECTORS = ("async", "sync", "workers")


@dataclass(frozen=True)
class RuntimeConfig:
    """How a run uses the machine. ``num_envs`` and ``vector`` change its numbers
    (another split of the epoch's steps, another stream of resets); ``tensorboard`` and
    ``torch_threads`` do not, and a resumed run may change them."""

    num_envs: int = 2
    """Parallel environments (one per core here); must divide steps_per_epoch."""
    vector: str = "workers"
    """workers (each worker process runs its env's share of the epoch with a copy of the
    policy), async (one worker process per env, stepped in lockstep) or sync (all in
    this process; the same run as async); see ``safegrasp.rollout``."""
    tensorboard: bool = True
    """Also write TensorBoard events under run_dir/tb."""
    torch_threads: int = 0
    """Threads for torch's ops in each of the update's loops; 0: the cores the env workers
    leave (``async``), or all of them (``sync``, ``workers``), halved for the update's
    two concurrent loops; sweeps set it."""

    def __post_init__(self) -> None:
        if self.vector not in VECTORS:
            raise ValueError(
                f"runtime.vector={self.vector!r}; allowed: {', '.join(map(repr, VECTORS))}"
            )
        if not (isinstance(self.num_envs, int) and self.num_envs >= 1):
            raise ValueError(f"runtime.num_envs={self.num_envs!r} must be an integer >= 1")
        if not (isinstance(self.torch_threads, int) and self.torch_threads >= 0):
            raise ValueError(
                f"runtime.torch_threads={self.torch_threads!r} must be an integer >= 0"
            )


@dataclass(frozen=True)
class DemosConfig:
    """Behaviour cloning from the scripted controller before the first epoch
    (:mod:`safegrasp.demos`; safegrasp envs with obs_mode full): ``episodes`` of it run
    in the training envs, the policy's mean fitted to its actions, then ``critic_warmup``
    epochs in which only the critics learn, and every later policy update also descends
    ``weight`` times the squared error to the demonstrated actions. Their steps and cost
    count as the run's."""

    episodes: int = 0
    """Demonstration episodes (0: no cloning)."""
    noise: FileOnly[float] = 0.2
    """Noise (std, action units) on the actions the demonstrations execute; the labels
    are the controller's noise-free actions."""
    iters: FileOnly[int] = 2000
    """Full-batch Adam steps of the cloning."""
    weight: FileOnly[float] = 1.0
    """Weight of the demonstrations' squared error in every later policy update (DAPG's
    term, constant: with the cloning alone Place's release learned to hover)."""
    critic_warmup: FileOnly[int] = 5
    """Epochs after the cloning in which only the critics (and the multiplier) learn."""

    def __post_init__(self) -> None:
        for name in ("episodes", "critic_warmup"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 0):
                raise ValueError(f"demos.{name}={value!r} must be an integer >= 0")
        if not (isinstance(self.iters, int) and self.iters >= 1):
            raise ValueError(f"demos.iters={self.iters!r} must be an integer >= 1")
        for name in ("noise", "weight"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and value >= 0):
                raise ValueError(f"demos.{name}={value!r} must be a number >= 0")


@dataclass(frozen=True)
class SelectConfig:
    """The final policy chosen among the last epochs' (:mod:`safegrasp.selection`): the
    policy of every ``every``-th epoch of the last ``last`` (the last epoch's among them)
    runs ``layouts`` seeded layouts of each of ``objects`` validation objects drawn from
    the training randomisation, and the most successful becomes ``final.pt``. Lift's
    recipe; measured on fresh seeds in docs/results.md ("The final policy chosen among
    the last epochs'")."""

    last: int = 50
    """Epochs at the end of training whose policies are candidates (0: the last epoch's
    policy is the final one, no validation)."""
    every: FileOnly[int] = 10
    """Epochs between two candidates."""
    objects: FileOnly[int] = 10
    """Validation objects (the training object alone when training draws none)."""
    layouts: FileOnly[int] = 20
    """Seeded layouts per validation object: 200 episodes per candidate; 50 could not
    tell policies a few points apart (docs/results.md)."""

    def __post_init__(self) -> None:
        for name, low in (("last", 0), ("every", 1), ("objects", 1), ("layouts", 1)):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= low):
                raise ValueError(f"select.{name}={value!r} must be an integer >= {low}")
