"""The ``safegrasp`` command: one subcommand per job, arguments from typed dataclasses."""

from __future__ import annotations

from dataclasses import dataclass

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


def main(argv: list[str] | None = None) -> None:
    """Entry point of the ``safegrasp`` command."""
    cmd = tyro.extras.subcommand_cli_from_dict({"demo": Demo}, args=argv)
    cmd.run()


if __name__ == "__main__":
    main()
