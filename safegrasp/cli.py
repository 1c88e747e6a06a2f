"""The ``safegrasp`` command: one subcommand per job, arguments from typed dataclasses."""

from __future__ import annotations

import json
import sys
import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import tyro

from safegrasp import evaluate as evaluation
from safegrasp import render, stages
from safegrasp.config import TrainConfig, load_config, merged_tables, read_table
from safegrasp.report import compare as comparison
from safegrasp.report import write_report
from safegrasp.sim import HELD_OUT, OBJECT_NAMES
from safegrasp.sweep import load_sweep, run_sweep


def _objects(names: tuple[str, ...]) -> list[str]:
    """Object names or files, with 'all' for the paper's five and 'held_out' for the
    household objects kept out of training."""
    out: list[str] = []
    for name in names or ("all",):
        group = {"all": OBJECT_NAMES, "held_out": HELD_OUT}.get(name, (name,))
        out += [n for n in group if n not in out]
    return out


@dataclass
class Demo:
    """The main job: train Lift's recipe (cPPO), evaluate on the paper's five objects, write
    the report and a GIF."""

    out: str = "runs/demo"
    """Directory of the demo's run and report."""
    epochs: int = 200
    """Training epochs of 1000 steps (the paper's 200)."""
    episodes: int = 40
    """Evaluation episodes per object."""
    config: str = ""
    """A TrainConfig file to train with instead of the recipe (its epochs give way to
    ``--epochs``), e.g. configs/paper.toml."""

    def run(self) -> None:

        base = TrainConfig.from_file(self.config) if self.config else TrainConfig()
        base = replace(base, epochs=self.epochs)
        report = comparison.compare(
            ["cppo"],
            seeds=1,
            steps=self.epochs * base.steps_per_epoch,
            out=Path(self.out),
            objects=_objects(()),
            episodes=self.episodes,
            base=base,
        )
        run_dir = Path(self.out) / "cppo-s0"
        frames, summary = render.record(run_dir, "teacup", episodes=1, seed=0)
        gif = render.save_video(frames, run_dir / "teacup.gif")
        print(
            f"run:    {run_dir}\neval:   {run_dir / 'eval.md'}\nreport: {report} "
            f"(and report.html)\nvideo:  {gif} ({summary[0]})"
        )
        print((run_dir / "eval.md").read_text())


@dataclass
class Eval:
    """Evaluate a run on objects (zero-shot transfer beyond the training object)."""

    run_dir: tyro.conf.Positional[str]
    """The run directory to evaluate."""
    objects: tuple[str, ...] = ("all",)
    """Objects to evaluate on: names, object files (.toml), 'all' (the paper's five) or
    'held_out' (the household objects kept out of training)."""
    episodes: int = 40
    """Seeded episodes per object."""
    seed: int = 10_000
    """Seed of the first episode."""
    stochastic: bool = False
    """Sample actions instead of acting on the policy's mean."""
    retry_stall: int | None = None
    """The coordinator's retry of a stalled approach for this evaluation (steps, 0 off;
    ``EnvConfig.retry_stall``); default: the run's own, else ``DEPLOY_RETRY_STALL`` (15)."""

    def run(self) -> None:

        evaluation.evaluate(
            Path(self.run_dir),
            _objects(self.objects),
            self.episodes,
            self.seed,
            self.stochastic,
            self.retry_stall,
        )
        print((Path(self.run_dir) / "eval.md").read_text())


@dataclass
class Compare:
    """Train the missing runs of algos x seeds, evaluate them, write tables and figures."""

    algos: tuple[str, ...] = ("ppo", "cppo")
    """Algorithms to compare."""
    seeds: int = 3
    """Seeds 0..seeds-1 per algorithm."""
    steps: int | None = None
    """Environment steps per run; default: the config's epochs x steps per epoch (the
    paper's 200 x 1000 for the recipe)."""
    out: str = "runs/compare"
    """Directory of the runs and the report."""
    objects: tuple[str, ...] = ("all",)
    """Evaluation objects."""
    episodes: int = 40
    """Evaluation episodes per object."""
    config: str = ""
    """A TrainConfig file every run starts from (e.g. configs/lift_person.toml); empty:
    the recipe."""

    def run(self) -> None:

        base = TrainConfig.from_file(self.config) if self.config else TrainConfig()
        report = comparison.compare(
            list(self.algos),
            self.seeds,
            self.steps or base.epochs * base.steps_per_epoch,
            Path(self.out),
            _objects(self.objects),
            self.episodes,
            base=base,
        )
        print(report.read_text())
        print(f"written: {report} and {report.with_suffix('.html')}")


@dataclass
class Render:
    """Record episodes as a GIF/MP4 (scripted policy when no run is given)."""

    run_dir: tyro.conf.Positional[str] = ""
    """A run directory, or empty for the scripted (or random) policy."""
    object: str = "cube"
    """Object to manipulate."""
    episodes: int = 1
    """Episodes to record."""
    seed: int = 0
    """Seed of the first episode."""
    out: str = "episode.gif"
    """Output file, .gif or .mp4."""
    policy: str = "scripted"
    """Without a run: 'scripted' or 'random'."""
    env: str = "safegrasp/PandaLift-v0"
    """Environment without a run."""
    stochastic: bool = False
    """A run's policy samples its actions (seeded) instead of acting on its mean."""

    def run(self) -> None:

        frames, summary = render.record(
            Path(self.run_dir) if self.run_dir else None,
            self.object,
            self.episodes,
            self.seed,
            self.policy,
            self.env,
            stochastic=self.stochastic,
        )
        print(f"{render.save_video(frames, Path(self.out))}: {len(frames)} frames; {summary}")


@dataclass
class Sweep:
    """A grid of runs from a flat TOML file, on a process pool or on Ray."""

    file: tyro.conf.Positional[str]
    """The sweep file (see safegrasp.sweep)."""
    out: str = "runs/sweep"
    """Directory of the sweep's runs."""
    backend: str = "local"
    """local (process pool) or ray."""
    address: str = ""
    """Ray only: 'auto' or a head node's address joins a cluster; empty starts a local Ray."""
    max_parallel: int = 0
    """Runs at once; 0 means one per core."""
    cpus_per_run: float = 1.0
    """Ray only: CPUs requested per run."""

    def run(self) -> None:

        specs = load_sweep(self.file, self.out)
        results = run_sweep(
            specs,
            Path(self.out),
            self.backend,
            self.max_parallel or None,
            self.address or None,
            self.cpus_per_run,
        )
        failed = [r for r in results if r["status"] == "failed"]
        print(
            f"{len(results) - len(failed)} runs done, {len(failed)} failed; see {self.out}/sweep.json"
        )
        if failed:
            raise SystemExit(1)


@dataclass
class Report:
    """Tables and figures from existing run directories (runs/<algo>-s<seed> under a folder)."""

    folder: tyro.conf.Positional[str]
    """A compare or sweep output folder."""

    def run(self) -> None:

        runs: dict[str, list[Path]] = {}
        limit = None
        for d in sorted(Path(self.folder).iterdir()):
            if d.is_dir() and (d / "progress.csv").is_file():
                cfg = load_config(d)
                # Group seeds of the same variant: the name up to "-s<seed>".
                label = (
                    d.name.rsplit("-s", 1)[0] if d.name.rsplit("-s", 1)[-1].isdigit() else cfg.algo
                )
                runs.setdefault(label, []).append(d)
                limit = cfg.ppo.cost_lim
        if not runs:
            raise SystemExit(f"no runs (folders with progress.csv) under {self.folder}")
        print(write_report(Path(self.folder), runs, limit).read_text())


def _train(argv: list[str]) -> None:
    """``safegrasp train [--config FILE] [--resume RUN_DIR] [config fields...]``."""

    argv = list(argv)
    resume = _pop_option(argv, "--resume")
    config_file = _pop_option(argv, "--config")
    if resume:
        if argv:
            raise SystemExit(f"--resume continues the saved config; drop the other options {argv}")
        record = Path(resume) / stages.STAGES_FILE
        if record.is_file():
            cfg = TrainConfig.from_dict(json.loads(record.read_text())["config"])
        else:
            cfg = load_config(Path(resume))
        stages.run(replace(cfg, run_dir=str(resume)), resume=True)
        return
    # The defaults: the recipe of the task (--env.task, or the file's), the file's keys on it.
    keys = read_table(Path(config_file)) if config_file else {}
    task, gym_id = _peek_option(argv, "--env.task"), _peek_option(argv, "--gym-id")
    if task:
        keys = merged_tables(keys, {"env": {"task": task}})
    default = TrainConfig.from_dict({**keys, "gym_id": gym_id} if gym_id else keys)
    cfg = tyro.cli(
        TrainConfig,
        default=default,
        args=argv,
        prog="safegrasp train",
        description="Train a task's recipe (Lift's by default; --env.task picks the task's), "
        "with --config FILE (a TOML or JSON file of these fields) and --resume RUN_DIR too.",
    )
    where = cfg.gym_id or f"{cfg.env_id} ({cfg.env.trained_on})"
    print(f"training {cfg.algo} on {where}, seed {cfg.seed} -> {cfg.path}")
    stages.run(cfg)


def _peek_option(argv: list[str], name: str) -> str:
    """The value of ``name VALUE`` (or ``name=VALUE``) in ``argv``, left in place."""
    return _pop_option(list(argv), name)


def _pop_option(argv: list[str], name: str) -> str:
    """Remove ``name VALUE`` (or ``name=VALUE``) from ``argv`` and return VALUE ('' if absent)."""
    for i, arg in enumerate(argv):
        if arg == name:
            if i + 1 >= len(argv):
                raise SystemExit(f"{name} needs a value")
            value = argv[i + 1]
            del argv[i : i + 2]
            return value
        if arg.startswith(name + "="):
            del argv[i]
            return arg.split("=", 1)[1]
    return ""


COMMANDS = {"train": _train}
"""Subcommands that parse their own arguments."""


def _warning_line(message, category, filename, lineno, line=None) -> str:
    """A warning as the command prints it: one line, no source location."""
    return f"safegrasp: warning: {message}\n"


def main(argv: list[str] | None = None) -> None:
    """Entry point of the ``safegrasp`` command (warnings print as one line)."""
    previous, warnings.formatwarning = warnings.formatwarning, _warning_line
    try:
        _main(argv)
    finally:
        warnings.formatwarning = previous


def _main(argv: list[str] | None) -> None:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] in COMMANDS:
        try:
            COMMANDS[argv[0]](argv[1:])
        except KeyboardInterrupt:
            raise SystemExit(130) from None
        except (ValueError, FileNotFoundError, RuntimeError) as exc:
            raise SystemExit(f"safegrasp {argv[0]}: error: {exc}") from None
        return
    if not argv or argv[0] in ("-h", "--help"):
        print(
            "safegrasp train [--config FILE] [--resume RUN_DIR] [fields]: train ppo, cppo or pid"
            " (safegrasp train --help lists the fields)\n"
        )
    subcommands = {
        "demo": Demo,
        "eval": Eval,
        "compare": Compare,
        "render": Render,
        "sweep": Sweep,
        "report": Report,
    }
    cmd = tyro.extras.subcommand_cli_from_dict(subcommands, args=argv, prog="safegrasp")
    try:
        cmd.run()
    except (ValueError, FileNotFoundError) as exc:
        raise SystemExit(f"safegrasp: error: {exc}") from None


if __name__ == "__main__":
    main()
