"""Pick the best snapshot of a run on validation objects drawn from the training distribution."""
import json, sys
from pathlib import Path
import numpy as np
from safegrasp.config import recipe
from safegrasp.envs.randomize import draw_object
from safegrasp.evaluate import deployed, load_policy, run_episodes

VAL = Path("/tmp/tr/valobj")

def val_objects():
    rng = np.random.default_rng(31337)
    paths = []
    for i in range(10):
        spec = draw_object(recipe().env.randomize, rng)
        p = VAL / f"v{i}.toml"
        lines = [f'name = "val{i}"', f'shape = "{spec.shape}"',
                 f"size = [{', '.join(repr(float(v)) for v in spec.size)}]",
                 f"mass = {spec.mass!r}", f"friction = {spec.friction!r}"]
        if spec.shape == "cup":
            lines.append(f"handle_size = [{', '.join(repr(float(v)) for v in spec.handle_size)}]")
        p.write_text("\n".join(lines) + "\n")
        paths.append(str(p))
    return paths

def score(run: Path, objs):
    actor, cfg = load_policy(run)
    cfg = deployed(cfg)
    recs = [r for o in objs for r in run_episodes(actor, cfg, o, 5, 80_000)]
    return float(np.mean([r["success"] for r in recs])), float(np.mean([r["cost"] for r in recs]))

if __name__ == "__main__":
    run = Path(sys.argv[1])
    objs = val_objects()
    cands = sorted((run / "snapshots").glob("epoch-*")) + [run]
    out = {}
    for c in cands:
        ep = 200 if c == run else int(c.name.split("-")[1])
        out[ep] = score(c, objs)
        print(ep, out[ep], flush=True)
    best = max(out, key=lambda e: (out[e][0], -out[e][1], e))
    (run / "selection.json").write_text(json.dumps({"scores": out, "best": best}, indent=1))
    print("best", best)
