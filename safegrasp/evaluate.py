"""Evaluation and zero-shot transfer: a trained policy on each object, seeded episodes.

The policy acts on its mean unless ``stochastic``, in the env it was trained in but for
three deployment-time settings (:func:`deployed`): the coordinator gives up an approach
that stalled for ``DEPLOY_RETRY_STALL`` steps and tries again (``EnvConfig.retry_stall``;
``retry_stall`` sets another count, 0 switches it off), the fingers close only low
enough to catch the object (``GripConfig.close_height``), and the hand stays over the
grasp point while they close (``GripConfig.hold_still``). A policy acts with its
observation normaliser's entries that never varied in training centred only
(:meth:`~safegrasp.algos.RunningNormalizer.centre_constant`): an unseen object's sizes
then reach it as a few centimetres rather than hundreds of standard deviations, which
zero-shot transfer needs (0-4% without it, docs/results.md). Per-episode records go to
``episodes.jsonl`` (so reports never re-run the simulator); per-object
metrics to ``eval.json`` and ``eval.md``. Training was on one object (the
cube by default), so the other objects measure the paper's zero-shot
transfer (§5.5).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import replace
from pathlib import Path

import torch

from safegrasp.algos import GaussianActor, NormalizedActor, RunningNormalizer
from safegrasp.checkpoint import CheckpointError, load_checkpoint, write_json, write_text
from safegrasp.config import CHECKPOINT, FINAL, TrainConfig, load_config
from safegrasp.envs.make import make_env
from safegrasp.grasp import HOLD_STILL, LIFT_SPEED
from safegrasp.metrics import failure_text, fmt, summarize
from safegrasp.sim import OBJECT_NAMES, get_spec

PAPER_TRANSFER = {"cube": 0.99, "tea_box": 0.95, "soap": 0.90, "teacup": 0.87, "remote": 0.85}
"""The paper's Figure 3: zero-shot success rate per object (40 attempts each)."""


DEPLOY_RETRY_STALL = 15
"""Steps after which a deployed policy's coordinator gives up a stalled approach (the
open hand low beside the object, no closer) and retries it from above, unless the run
trained with a retry of its own. Training does without it, and it does not change the
policy; at evaluation it lifted the recipe's success on every seed measured
(docs/results.md)."""

UNRECORDED = {"close_height": False, "hold_still": 0, "lift_speed": 1.0}
"""The gripper's deployment settings, and what an episode record or ``eval.json``
without one of them was evaluated with."""


def _grip_tags(cfg: TrainConfig) -> dict:
    """The gripper's deployment settings of ``cfg``, as records and ``eval.json`` carry them."""
    return {name: getattr(cfg.env.grip, name) for name in UNRECORDED}


def _same_grip_tags(result: dict, tags: dict) -> bool:
    """Whether ``result`` (an ``eval.json`` or an episode record) carries the gripper's
    deployment settings of ``tags`` (a missing one: its :data:`UNRECORDED` default)."""
    return all(result.get(name, default) == tags[name] for name, default in UNRECORDED.items())


def same_grip(result: dict, cfg: TrainConfig) -> bool:
    """Whether an ``eval.json`` (or an episode record) ``result`` was evaluated with the
    gripper's deployment settings of ``cfg``."""
    return _same_grip_tags(result, _grip_tags(cfg))


def deployed(cfg: TrainConfig, retry_stall: int | None = None) -> TrainConfig:
    """The config a trained policy acts in after training: ``cfg`` with the stall retry of
    :data:`DEPLOY_RETRY_STALL` (or ``retry_stall`` if given; 0: none), the gripper's
    closing height (``GripConfig.close_height``) and the hand held over the grasp point
    while the fingers close (:data:`~safegrasp.grasp.HOLD_STILL`, a full close, however
    the run trained: a policy trained without it goes on moving while the fingers close
    and pushes a tall object over; docs/results.md, "The hand held over the grasp point
    while the fingers close") and a gentle lift (:data:`~safegrasp.grasp.LIFT_SPEED`: a
    full-speed lift drags a tall bottle out of the fingers; docs/results.md, "A gentle
    lift")."""
    if retry_stall is None:
        retry_stall = cfg.env.retry_stall or DEPLOY_RETRY_STALL
    grip = replace(cfg.env.grip, close_height=True, hold_still=HOLD_STILL, lift_speed=LIFT_SPEED)
    return replace(cfg, env=replace(cfg.env, retry_stall=retry_stall, grip=grip))


def load_policy(run_dir: Path) -> tuple[NormalizedActor, TrainConfig]:
    """The run's final policy (or its latest checkpoint's), its normaliser's constant
    entries centred only, and its training config."""
    run_dir = Path(run_dir)
    if (run_dir / FINAL).is_file():
        state = load_checkpoint(run_dir / FINAL)
        actor_state = state["actor"]
    elif (run_dir / CHECKPOINT).is_file():
        state = load_checkpoint(run_dir / CHECKPOINT)
        actor_state = {
            k[len("pi.") :]: v for k, v in state["learner"]["ac"].items() if k.startswith("pi.")
        }
    else:
        raise CheckpointError(f"{run_dir} has no {FINAL} or {CHECKPOINT} to evaluate")
    cfg = TrainConfig.from_dict(state["config"])
    obs_dim = int(state["obs_dim"])
    actor = GaussianActor(
        obs_dim, int(state["act_dim"]), cfg.ppo.hidden_sizes, cfg.ppo.log_std_init, *cfg.experts
    )
    try:
        actor.load_state_dict(actor_state)
    except RuntimeError as exc:
        raise CheckpointError(
            f"{run_dir}: the policy's weights do not fit its config: {exc}"
        ) from None
    actor.eval()
    norm = None
    if state.get("obs_norm") is not None:
        norm = cfg.normalizer(obs_dim) or RunningNormalizer(obs_dim)
        norm.load_state_dict(state["obs_norm"])
        norm.centre_constant()
    return NormalizedActor(actor, norm), cfg


def policy_action(actor, obs, generator: torch.Generator | None = None):
    """The actor's action at ``obs``: its mean, or with ``generator`` a sample from it
    (an own generator: acting never touches torch's global RNG)."""
    with torch.no_grad():
        dist = actor.distribution(torch.as_tensor(obs, dtype=torch.float32)[None])
        act = dist.mean
        if generator is not None:
            act = act + dist.stddev * torch.randn(act.shape, generator=generator)
    return act[0].numpy()


def run_episodes(
    actor, cfg: TrainConfig, object_name: str, episodes: int, seed: int, stochastic: bool = False
) -> list[dict]:
    """Seeded episodes (seeds ``seed``..``seed+episodes-1``) of ``actor`` on ``object_name``."""
    env = make_env(cfg, object=object_name)
    period = (
        env.unwrapped.config.physics.control_period if hasattr(env.unwrapped, "config") else 1.0
    )
    gen = torch.Generator().manual_seed(seed) if stochastic else None
    records = []
    try:
        for i in range(episodes):
            obs, _ = env.reset(seed=seed + i)
            ret = cost = 0.0
            steps, periods, done, info = 0, 0, False, {}
            while not done:
                obs, reward, terminated, truncated, info = env.step(policy_action(actor, obs, gen))
                ret += float(reward)
                cost += float(info.get("cost", 0.0))
                steps += 1
                periods += int(info.get("control_periods", 1))  # a retry's back-off: more
                done = terminated or truncated
            records.append(
                {
                    "object": object_name,
                    "episode": i,
                    "seed": seed + i,
                    "success": bool(info.get("is_success", False)),
                    "steps": steps,
                    "sim_seconds": periods * period,
                    "cost": cost,
                    "return": ret,
                    "retries": int(info.get("retries", 0)),
                    "sim_fault": bool(info.get("sim_fault", False)),
                    # where a failure ended: the phase that ran out of time, or the fault
                    "end_phase": str(info.get("phase", "")),
                    "fault_reason": str(info.get("fault_reason", "")),
                }
            )
    finally:
        env.close()
    return records


def evaluate(
    run_dir: Path,
    objects: list[str] | None = None,
    episodes: int = 40,
    seed: int = 10_000,
    stochastic: bool = False,
    retry_stall: int | None = None,
) -> dict:
    """Evaluate a run on ``objects``; write episodes.jsonl, eval.json and eval.md; return the metrics."""
    run_dir = Path(run_dir)
    objects = list(objects or OBJECT_NAMES)
    for name in objects:
        get_spec(name)  # a shipped name or an object file; else a clear error, before any episode
    if episodes < 1:
        raise ValueError(f"episodes={episodes} must be >= 1")
    actor, trained = load_policy(run_dir)
    cfg = deployed(trained, retry_stall)
    path = run_dir / "episodes.jsonl"
    previous = read_records(path) if path.is_file() else []
    seeds = list(range(seed, seed + episodes))
    tags = {
        "policy_id": _policy_id(run_dir),
        "stochastic": stochastic,
        "retry_stall": cfg.env.retry_stall,
        **_grip_tags(cfg),
    }

    def asked(r: dict, name: str) -> bool:  # an episode this call is for
        return r["object"] == name and _of_evaluation(r, tags, seeds, trained.env.retry_stall)

    # Episodes of other objects, seeds, modes or policies stay in the file.
    kept = [r for r in previous if not any(asked(r, name) for name in objects)]
    records: list[dict] = []
    for name in objects:
        # An interrupted evaluation resumes: an object already done with this
        # policy, these seeds and this mode is not run again.
        done = [r for r in previous if asked(r, name)]
        if sorted(r["seed"] for r in done) == seeds:
            records += sorted(done, key=lambda r: r["seed"])
        else:
            fresh = run_episodes(actor, cfg, name, episodes, seed, stochastic)
            records += [{**r, **tags} for r in fresh]
        lines = (json.dumps(r) + "\n" for r in kept + records)
        write_text(path, "".join(lines))  # after every object
    result = metrics_from_records(records, cfg, episodes, seed, stochastic)
    write_json(run_dir / "eval.json", result)
    write_text(run_dir / "eval.md", eval_markdown(result))
    return result


def _of_evaluation(r: dict, tags: dict, seeds, trained_retry: int) -> bool:
    """Whether episode record ``r`` is one of the evaluation whose records carry ``tags``
    (policy_id, stochastic, retry_stall and the gripper's :data:`UNRECORDED` settings)
    and whose seeds are ``seeds``."""
    return (
        r.get("policy_id") == tags["policy_id"]
        and r.get("stochastic") == tags["stochastic"]
        and r.get("retry_stall", trained_retry) == tags["retry_stall"]
        and _same_grip_tags(r, tags)
        and r["seed"] in seeds
    )


def evaluated_records(run_dir: Path) -> list[dict]:
    """The episodes of the run's last evaluation, the one its ``eval.json`` describes
    (``episodes.jsonl`` keeps other evaluations' too: other seeds, modes, settings or
    policies); every record when there is no ``eval.json``."""
    run_dir = Path(run_dir)
    path, done = run_dir / "episodes.jsonl", run_dir / "eval.json"
    records = read_records(path) if path.is_file() else []
    if not records or not done.is_file():
        return records
    result = json.loads(done.read_text())
    tags = {
        "policy_id": _policy_id(run_dir),
        "stochastic": result["policy"] == "stochastic",
        "retry_stall": result["retry_stall"],
        **{name: result.get(name, default) for name, default in UNRECORDED.items()},
    }
    seeds = range(result["seed"], result["seed"] + result["episodes"])
    trained = load_config(run_dir).env.retry_stall
    return [
        r
        for r in records
        if r["object"] in result["objects"] and _of_evaluation(r, tags, seeds, trained)
    ]


def _policy_id(run_dir: Path) -> str:
    """A fingerprint of the policy file evaluated, so stale records are never reused."""
    name = FINAL if (run_dir / FINAL).is_file() else CHECKPOINT
    return hashlib.sha256((run_dir / name).read_bytes()).hexdigest()[:16]


def metrics_from_records(
    records: list[dict],
    cfg: TrainConfig,
    episodes: int,
    seed: int,
    stochastic: bool,
) -> dict:
    """Per-object metrics of a list of episode records (as read from episodes.jsonl)."""
    by_object: dict[str, list[dict]] = {}
    for r in records:
        by_object.setdefault(r["object"], []).append(r)
    return {
        "algo": cfg.algo,
        "env": cfg.env_id,
        "train_object": cfg.env.trained_on,
        "seed": seed,
        "episodes": episodes,
        "policy": "stochastic" if stochastic else "mean",
        "retry_stall": cfg.env.retry_stall,
        **_grip_tags(cfg),
        "objects": {name: summarize(rs) for name, rs in by_object.items()},
    }


def read_records(path: Path) -> list[dict]:
    """Episode records from an ``episodes.jsonl``."""
    return [json.loads(line) for line in Path(path).read_text().splitlines() if line.strip()]


def eval_markdown(result: dict) -> str:
    """The evaluation as a Markdown table, the paper's zero-shot success beside ours."""
    stall = result["retry_stall"]
    retry = f"after {stall} steps" if stall else "off"
    gate = "; the fingers close only low enough to catch the object"
    hold = result.get("hold_still", 0)
    still = f"; the hand stays over the grasp point for up to {hold} steps while they close"
    speed = result.get("lift_speed", 1.0)
    lift = f"; a held object rises at {speed:g} of the full step"
    lines = [
        f"# Evaluation: {result['algo']} trained on {result['train_object']} ({result['env']})",
        "",
        f"{result['episodes']} seeded episodes per object from seed {result['seed']}, "
        f"policy acting on its {result['policy']}; the coordinator's retry of a stalled "
        f"approach: {retry}{gate if result.get('close_height') else ''}"
        f"{still if hold else ''}{lift if speed < 1 else ''}.",
        "",
        "| object | success (95% CI) | paper | mean / median steps | mean s | violations | "
        "mean cost | avg regret | mean return |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, m in result["objects"].items():
        lo, hi = m["success_ci95"]
        paper = PAPER_TRANSFER.get(name)
        tag = " (train)" if name == result["train_object"] else ""
        lines.append(
            f"| {name}{tag} | {m['success_rate']:.0%} [{lo:.0%}, {hi:.0%}] | "
            f"{f'{paper:.0%}' if paper is not None else '-'} | "
            f"{fmt(m['mean_steps'], '.1f')} / {fmt(m['median_steps'], '.1f')} | "
            f"{fmt(m['mean_seconds'])} | {m['episodes_with_violation']}/{m['episodes']} | "
            f"{fmt(m['mean_episode_cost'])} | {fmt(m['average_regret'], '.4f')} | "
            f"{fmt(m['mean_return'], '.1f')} |"
        )
    ended = [f"- {name}: {failure_text(m['failures'])}" for name, m in result["objects"].items()]
    lines += ["", "How the failures ended:", "", *ended]
    return "\n".join(lines) + "\n"
