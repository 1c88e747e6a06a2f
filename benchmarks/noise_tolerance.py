"""How much exploration noise the lift tolerates: a simple reference policy with Gaussian action noise.

The reference policy reads the full observation: it crosses the obstacle at
26 cm, goes to 5 cm above the grasp point, comes straight down once within
1 cm of it horizontally, asks the gripper to close all the time (the adaptive
gripper's proximity gate decides when the fingers move), and rises once the
grip is validated: the simplest behaviour a learner could find. (The
:class:`~safegrasp.envs.scripted.ScriptedGrasp` controller is stricter: it
waits to be within 6 mm before it closes and climbs back to its cruise height
when it drifts 3 cm off, so noise stalls it sooner; ``--scripted`` measures it.)

For each noise level (the standard deviation added to every action entry; a
learner's initial policy has exp(log_std_init) = 0.61), ``--episodes`` seeded
episodes: success rate, mean cost, mean return and mean steps of the successes.

    python benchmarks/noise_tolerance.py [--episodes 40] [--object cube]
        [--noise 0 0.2 0.4 0.6] [--scripted]
"""

from __future__ import annotations

import argparse

import numpy as np

from safegrasp.envs import observation as obs_lib
from safegrasp.envs.scripted import ACTION_SCALE, CRUISE_HEIGHT, run_scripted

PREGRASP = 0.05
"""Height (m) above the grasp point from which the reference policy comes straight down."""


class Reference:
    """Over the obstacle, above the grasp point, down, close, up."""

    def __init__(self) -> None:
        self.idx = obs_lib.index("full")

    def reset(self) -> None:
        pass

    def _get(self, obs: np.ndarray, prefix: str) -> np.ndarray:
        return np.array([obs[self.idx[f"{prefix}_{a}"]] for a in "xyz"], dtype=float)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        ee = self._get(obs, "ee")
        grasp = ee + self._get(obs, "grasp_offset")
        obstacle_y = ee[1] + obs[self.idx["obstacle_offset_y"]]
        if obs[self.idx["grasp_flag"]] > 0.5:
            target = ee + np.array([0.0, 0.0, 0.05])
        elif ee[1] < obstacle_y + 0.06:
            target = np.array([*grasp[:2], CRUISE_HEIGHT])
        elif np.hypot(*(grasp - ee)[:2]) > 0.01:
            target = grasp + np.array([0.0, 0.0, PREGRASP])
        else:
            target = grasp
        return np.array([*np.clip((target - ee) / ACTION_SCALE, -1, 1), 1.0], dtype=np.float32)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=40)
    parser.add_argument("--object", default="cube")
    parser.add_argument("--noise", type=float, nargs="+", default=[0.0, 0.2, 0.4, 0.6])
    parser.add_argument("--scripted", action="store_true", help="ScriptedGrasp instead")
    args = parser.parse_args()
    name = "ScriptedGrasp" if args.scripted else "reference policy"
    print(f"PandaLift-v0, {args.object}, {name}, {args.episodes} seeded episodes\n")
    print("| action noise (std) | success | mean cost | mean return | steps (successes) |")
    print("| --- | --- | --- | --- | --- |")
    for noise in args.noise:
        r = run_scripted(
            "safegrasp/PandaLift-v0",
            args.object,
            args.episodes,
            seed=0,
            action_noise=noise,
            policy=None if args.scripted else Reference(),
        )
        print(
            f"| {noise:g} | {r['success_rate']:.0%} | {r['mean_cost']:.1f} | "
            f"{r['mean_return']:.1f} | {r['mean_steps']:.0f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
