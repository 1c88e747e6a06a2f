"""Sweeps: a grid of training runs (plus their evaluations) from one TOML file.

    algos = ["ppo", "cppo"]       # grid axis
    seeds = [0, 1, 2]             # grid axis
    epochs = 200                  # a scalar is fixed for every run
    episodes = 40                 # evaluation episodes per object (0: no evaluation)
    objects = ["cube", "soap"]    # evaluation objects (default: all)

    [ppo]
    cost_lim = [5, 25]            # any key of a config file, at any depth; a list is an axis
    [env]
    object = "cube"

Every key but the evaluation's is a config file's (:class:`~safegrasp.config.TrainConfig`,
its ``[env]`` and ``[ppo]`` tables and theirs), read by the same code. A field whose
value is itself a list (``env.grasp_mechanics``, ``ppo.hidden_sizes``) is a grid axis
only when given as a list of lists. Each run starts from the recipe of its
``env.task`` (Lift's by default), as ``safegrasp train`` does. Each run lives in
``out/<name>`` and is a normal training run plus its evaluation; it counts as
finished when its ``final.pt`` (and ``eval.json``, if evaluating) exist, so a
sweep run again redoes only what is unfinished. A run that raises is reported
with its error and the others go on.

Backends: ``local`` (a process pool, no extra dependency) and ``ray`` (Ray
tasks with a CPU request per run; ``address="auto"`` or a head node's address
joins a cluster, no address starts a local instance).
"""

from __future__ import annotations

import concurrent.futures as cf
import itertools
import json
import multiprocessing as mp
import os
import time
import traceback
from dataclasses import dataclass, replace
from pathlib import Path

from safegrasp.checkpoint import write_json
from safegrasp.config import FINAL, TrainConfig, leaves
from safegrasp.files import read_toml
from safegrasp.logger import read_csv
from safegrasp.report.compare import ensure_run
from safegrasp.sim import OBJECT_NAMES
from safegrasp.stages import STAGES_FILE
from safegrasp.stages import run as run_stages

SWEEP_KEYS = {"algos": "algo", "seeds": "seed"}
"""Plural sweep keys and the TrainConfig field each sets."""
EVAL_KEYS = ("episodes", "objects", "eval_seed")


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: its name, training config and evaluation settings."""

    name: str
    config: TrainConfig
    objects: tuple[str, ...]
    episodes: int
    eval_seed: int

    def finished(self) -> bool:
        """Recognised by its files, not by a log line."""
        run = self.config.path
        return (run / FINAL).is_file() and (self.episodes == 0 or (run / "eval.json").is_file())


def load_sweep(path: str | Path, out: str | Path) -> list[RunSpec]:
    """Expand the grid of a sweep file into runs under ``out``; unknown keys are errors."""
    path = Path(path)
    data = read_toml(path, "sweep file")
    return expand(data, Path(out))


def expand(data: dict, out: Path) -> list[RunSpec]:
    """The runs of a parsed sweep file (see the module docstring)."""
    episodes = int(data.get("episodes", 40))
    objects = tuple(data.get("objects", ()))
    eval_seed = int(data.get("eval_seed", 10_000))
    flat = leaves({SWEEP_KEYS.get(k, k): v for k, v in data.items() if k not in EVAL_KEYS})
    default = TrainConfig()
    axes = {k: v for k, v in flat.items() if _is_axis(default, k, v)}
    for key, value in axes.items():
        if not value:
            raise ValueError(f"sweep key {key!r} is an empty list")
    specs = []
    names = list(axes)
    for combo in itertools.product(*(axes[n] for n in names)):
        values = {**flat, **dict(zip(names, combo, strict=True))}
        label = _label(values, names)
        table: dict = {"run_dir": str(out / label)}
        for key, value in values.items():
            *tables, last = key.split(".")
            node = table
            for name in tables:
                node = node.setdefault(name, {})
            node[last] = value
        cfg = TrainConfig.from_dict(table)
        specs.append(RunSpec(label, cfg, objects, episodes, eval_seed))
    return specs


def _is_axis(default, key: str, value) -> bool:
    """A list is an axis, but for a field that holds a tuple: then a list of lists is."""
    if not isinstance(value, list):
        return False
    node = default
    for name in key.split("."):
        node = getattr(node, name, None)
    return not isinstance(node, tuple) or bool(value and isinstance(value[0], list))


def _label(values: dict, axes: list[str]) -> str:
    """``<algo>[-key=value...]-s<seed>``: the seed last, so reports group runs by what precedes it."""
    parts = [str(values.get("algo", "cppo"))]
    for name in axes:
        if name not in ("algo", "seed"):
            v = values[name]
            v = "+".join(map(str, v)) if isinstance(v, list) else v
            parts.append(f"{name.rsplit('.', 1)[-1]}={v}")
    parts.append(f"s{values.get('seed', 0)}")
    return "-".join(parts)


def run_one(spec: RunSpec) -> dict:
    """Train and evaluate one run; never raises: a failure is returned with its error."""
    t0 = time.perf_counter()
    try:
        objects = list(spec.objects) or None
        if spec.episodes > 0:
            ensure_run(
                spec.config,
                objects or list(OBJECT_NAMES),
                spec.episodes,
                spec.eval_seed,
                progress=False,
            )
        elif not (spec.config.path / FINAL).is_file():
            path = spec.config.path
            resume = (path / "checkpoint.pt").is_file() or (path / STAGES_FILE).is_file()
            run_stages(spec.config, resume=resume, progress=False)
        return {
            "name": spec.name,
            "status": "done",
            "seconds": time.perf_counter() - t0,
            **_summary(spec),
        }
    except Exception as exc:  # one failed run must not stop the sweep
        return {
            "name": spec.name,
            "status": "failed",
            "seconds": time.perf_counter() - t0,
            "error": f"{type(exc).__name__}: {exc}",
            "traceback": traceback.format_exc(),
        }


def _summary(spec: RunSpec) -> dict:
    rows = read_csv(spec.config.path / "progress.csv")
    out = {
        "train_success": rows[-1]["SuccessRate"] if rows else None,
        "train_cost": rows[-1]["AverageEpCost"] if rows else None,
        "return": rows[-1]["AverageEpRet"] if rows else None,
        "cost_lim": spec.config.ppo.cost_lim,
    }
    ev = spec.config.path / "eval.json"
    if ev.is_file():
        m = json.loads(ev.read_text())["objects"].get(spec.config.env.object)
        if m:
            out.update(
                eval_success=m["success_rate"],
                eval_cost=m["mean_episode_cost"],
                **{"return": m["mean_return"]},
            )
    return out


def best_feasible(results: list[dict]) -> dict | None:
    """The best finished run: cost within its limit first, then success, then return."""
    done = [r for r in results if r["status"] == "done"]
    if not done:
        return None

    def key(r):
        cost = r.get("eval_cost", r.get("train_cost"))
        success = r.get("eval_success", r.get("train_success")) or 0.0
        feasible = cost is not None and cost == cost and cost <= r["cost_lim"]
        ret = r.get("return")
        return (feasible, success, ret if ret is not None and ret == ret else float("-inf"))

    return max(done, key=key)


def run_sweep(
    specs: list[RunSpec],
    out: Path,
    backend: str = "local",
    max_parallel: int | None = None,
    address: str | None = None,
    cpus_per_run: float = 1.0,
    echo=print,
) -> list[dict]:
    """Run every unfinished spec; write ``out/sweep.json``; return one result per spec."""
    if backend not in ("local", "ray"):
        raise ValueError(f"backend={backend!r}; allowed: 'local', 'ray'")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    parallel = max(1, max_parallel or (os.cpu_count() or 1))
    # Parallel runs must share the cores: torch's default of one thread per core
    # in every run oversubscribes them (2 local runs took 1.5x the time of 1).
    threads = (
        max(1, (os.cpu_count() or 1) // parallel)
        if backend == "local"
        else max(1, int(cpus_per_run))
    )
    todo = [_with_threads(s, threads) for s in specs if not s.finished()]
    results = [
        {"name": s.name, "status": "done", "skipped": True, **_summary(s)}
        for s in specs
        if s.finished()
    ]
    echo(
        f"sweep: {len(specs)} runs, {len(results)} already finished, {len(todo)} to run ({backend})"
    )
    parallel = max(1, max_parallel or (os.cpu_count() or 1))

    def report(r):
        results.append(r)
        failed = sum(1 for x in results if x["status"] == "failed")
        done = len(results) - failed
        best = best_feasible(results)
        line = f"[{done} done / {len(specs) - len(results)} left / {failed} failed] {r['name']}: {r['status']}"
        if r["status"] == "failed":
            line += f" ({r['error']})"
        if best:
            line += f" | best feasible so far: {best['name']}"
        echo(line)

    if todo and backend == "local":
        ctx = mp.get_context("spawn")  # fresh interpreters: no forked torch or PyBullet state
        with cf.ProcessPoolExecutor(max_workers=min(parallel, len(todo)), mp_context=ctx) as pool:
            for fut in cf.as_completed([pool.submit(run_one, s) for s in todo]):
                report(fut.result())
    elif todo:
        _run_ray(todo, address, cpus_per_run, parallel, report)
    order = {s.name: i for i, s in enumerate(specs)}
    results.sort(key=lambda r: order[r["name"]])
    write_json(out / "sweep.json", {"results": results, "best": best_feasible(results)})
    return results


def _with_threads(spec: RunSpec, threads: int) -> RunSpec:
    """``spec`` with ``threads`` torch threads, unless its config sets its own."""
    runtime = spec.config.runtime
    if runtime.torch_threads:
        return spec
    runtime = replace(runtime, torch_threads=threads)
    return replace(spec, config=replace(spec.config, runtime=runtime))


def _run_ray(todo: list[RunSpec], address: str | None, cpus: float, parallel: int, report) -> None:
    try:
        import ray
    except ImportError:
        raise ValueError("the ray backend needs Ray: pip install 'safegrasp[ray]'") from None
    started_here = not ray.is_initialized()
    if started_here:
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(
                num_cpus=max(parallel * cpus, cpus), log_to_driver=False, include_dashboard=False
            )
    remote = ray.remote(num_cpus=cpus, max_retries=1)(run_one)
    try:
        pending = {}
        queue = list(todo)
        while queue or pending:
            while queue and len(pending) < parallel:
                spec = queue.pop(0)
                pending[remote.remote(spec)] = spec
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                spec = pending.pop(ref)
                try:
                    report(ray.get(ref))
                except Exception as exc:  # the worker died (node lost): report, go on
                    report(
                        {
                            "name": spec.name,
                            "status": "failed",
                            "error": f"{type(exc).__name__}: {exc}",
                        }
                    )
    finally:
        if started_here:
            ray.shutdown()
