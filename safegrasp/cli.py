"""The ``safegrasp`` command: one subcommand per job, arguments from typed dataclasses."""

from __future__ import annotations

import sys
from dataclasses import dataclass, replace
from pathlib import Path

import tyro


@dataclass
class Demo:
    """The main job on the defaults."""

    episodes: int = 5
    """Scripted episodes per object."""
    seed: int = 0
    """Seed of the first episode."""

    def run(self) -> None:
        from safegrasp.envs.scripted import run_scripted
        from safegrasp.sim import OBJECT_NAMES

        print("Scripted grasp of every object on safegrasp/PandaLift-v0:")
        for name in OBJECT_NAMES:
            r = run_scripted("safegrasp/PandaLift-v0", name, self.episodes, self.seed)
            print(
                f"  {name:8s} success {r['success_rate']:.0%}  mean cost {r['mean_cost']:.2f}"
                f"  mean steps {r['mean_steps']:.1f}"
            )


def _train(argv: list[str]) -> None:
    """``safegrasp train [--config FILE] [--resume RUN_DIR] [config fields...]``."""
    from safegrasp.train import TrainConfig, load_config, train

    argv = list(argv)
    resume = _pop_option(argv, "--resume")
    config_file = _pop_option(argv, "--config")
    if resume:
        if argv:
            raise SystemExit(f"--resume continues the saved config; drop the other options {argv}")
        cfg = load_config(Path(resume))
        cfg = replace(cfg, run_dir=str(resume))
        train(cfg, resume=True)
        return
    default = TrainConfig.from_file(config_file) if config_file else TrainConfig()
    cfg = tyro.cli(
        TrainConfig,
        default=default,
        args=argv,
        prog="safegrasp train",
        description="Train ppo, cppo or pid; --config FILE and --resume RUN_DIR too.",
    )
    print(f"training {cfg.algo} on {cfg.env} ({cfg.object}), seed {cfg.seed} -> {cfg.path}")
    train(cfg)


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


def main(argv: list[str] | None = None) -> None:
    """Entry point of the ``safegrasp`` command."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] in COMMANDS:
        try:
            COMMANDS[argv[0]](argv[1:])
        except KeyboardInterrupt:
            raise SystemExit(130) from None
        except (ValueError, FileNotFoundError) as exc:
            raise SystemExit(f"safegrasp {argv[0]}: error: {exc}") from None
        return
    cmd = tyro.extras.subcommand_cli_from_dict({"demo": Demo}, args=argv)
    cmd.run()


if __name__ == "__main__":
    main()
