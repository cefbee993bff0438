"""Throw mutated inputs at the loaders and the runner; count the outcomes.

    python tools/fuzz_inputs.py --count 10000 --seed 1

Five kinds of input, in turn: case tables with values replaced, deleted or added (the shipped
examples as bases), case-file text with garbage inserted, ``--set`` overrides (known and
made-up paths, random values), study files (the shipped studies, mutated the same way) and
checkpoints of a real run with arrays replaced, reshaped, retyped or cut. A case the loader
accepts is also built and run for two steps (the time step and the end set so, and only below
``--largest`` particles; bigger ones are counted as "accepted, not run"). Outcomes: accepted;
refused with CaseError (or ValueError for a checkpoint: what the resume turns into a message);
a SimulationError from the run (the health checks stopping it cleanly); crash (any other
exception: a traceback the user would see). A crashing input is printed with its seed, to be
kept as an explicit example in tests/. Exit status 1 if anything crashed.
"""

from __future__ import annotations

import argparse
import copy
import math
import random
import sys
import tempfile
import tomllib
import traceback
from collections import Counter
from pathlib import Path

import numpy as np

from particleflow.core.errors import CaseError, SimulationError
from particleflow.io.case_file import build_simulation, case_from_text, validate
from particleflow.io.checkpoint import read_checkpoint, restore_checkpoint, write_checkpoint
from particleflow.study.spec import study_from_dict
from particleflow.testing import TINY_DAM_BREAK

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
TINY = TINY_DAM_BREAK
ODD = [0, 0.0, -1, -1.0, 1e300, -1e-300, math.nan, math.inf, -math.inf, "", "x", "nonsingular",
       True, False, [], {}, [1, 2], {"type": "none"}, 2**63, "../../up", "a,b", "\n"]


def _value(rng: random.Random):
    pick = rng.random()
    if pick < 0.4:
        return rng.choice(ODD)
    if pick < 0.7:
        return rng.uniform(-1e3, 1e3) * 10 ** rng.randint(-8, 3)
    if pick < 0.85:
        return rng.randint(-10, 10**6)
    return "".join(rng.choice("abz_.-/ 0é\\") for _ in range(rng.randint(0, 8)))


def _places(node):
    if isinstance(node, dict):
        for key, value in list(node.items()):
            yield node, key
            yield from _places(value)
    elif isinstance(node, list):
        for index, value in enumerate(node):
            yield node, index
            yield from _places(value)


def _mutate(raw, rng: random.Random):
    raw = copy.deepcopy(raw)
    for _ in range(rng.randint(1, 4)):
        places = list(_places(raw))
        if not places:
            break
        container, key = rng.choice(places)
        action = rng.choice(("replace", "delete", "add", "perturb", "perturb"))
        if action == "perturb":  # a plausible value: the runner gets cases to run
            value = container[key]
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                container[key] = type(value)(value * rng.uniform(0.5, 2.0))
        elif action == "replace":
            container[key] = _value(rng)
        elif action == "delete":
            del container[key]
        elif isinstance(container, dict):
            container[str(_value(rng))[:8] or "k"] = _value(rng)
        else:
            container.append(_value(rng))
    return raw


def _try_run(case, largest: int) -> str:
    """Build and run two steps of an accepted case."""
    values = copy.deepcopy(case.values)
    values["time"]["end"] = 2 * values["time"]["dt"]
    values["output"]["snapshots"] = False
    values["output"]["plots"] = False
    try:
        small = validate(values)
    except CaseError:
        return "refused"
    try:
        sim = build_simulation(small)
    except CaseError:
        return "refused"
    if sim.state.count > largest:
        return "accepted, not run"
    try:
        while not sim.finished:
            sim.step()
    except SimulationError:
        return "stopped by a health check"
    return "accepted"


class Fuzzer:
    def __init__(self, rng: random.Random, largest: int):
        self.rng, self.largest = rng, largest
        self.cases = [tomllib.loads(TINY)] + [
            tomllib.loads(p.read_text()) for p in (EXAMPLES / "sloshing_coarse.toml",
                                                   EXAMPLES / "dam_break.toml",
                                                   EXAMPLES / "fig4" / "baffles_h0.4_w0.2.toml")]
        self.studies = [(tomllib.loads(p.read_text()), p)
                        for p in sorted((EXAMPLES / "studies").glob("*.toml"))]
        self._checkpoint = None

    def case_table(self):
        raw = _mutate(self.rng.choice(self.cases), self.rng)
        return self._case(lambda: validate(raw))

    def case_text(self):
        cut = self.rng.randint(0, len(TINY))
        garbage = "".join(self.rng.choice("[]=\"'#.,\n {}abc0123é\\") for _ in
                          range(self.rng.randint(1, 12)))
        text = TINY[:cut] + garbage + TINY[cut:]
        return self._case(lambda: case_from_text(text))

    def override(self):
        known = ["case.spacing", "time.dt", "time.end", "geometry.tank.width",
                 "components.kernel.type", "components.projection.stabilisation", "health.on_escape",
                 "scheme.preset", "output.every", "probes.0.position", "motion.type",
                 "components.boundary.type", "influence_radius.laplacian"]
        path = self.rng.choice(known) if self.rng.random() < 0.7 else str(_value(self.rng))
        value = _value(self.rng)
        text = value if isinstance(value, str) else repr(value)
        return self._case(lambda: case_from_text(TINY, [f"{path}={text}"]))

    def study(self):
        raw, path = self.rng.choice(self.studies)
        mutated = _mutate(raw, self.rng)
        try:
            study_from_dict(mutated, path)
        except CaseError:
            return "refused"
        return "accepted"

    def checkpoint(self):
        case, arrays = self._base_checkpoint()
        arrays = dict(arrays)
        key = self.rng.choice(sorted(arrays))
        value = arrays[key]
        action = self.rng.choice(("nan", "shape", "type", "cut", "drop", "index", "scalar"))
        if action == "nan" and value.dtype.kind == "f" and value.size:
            value = value.copy()
            value.flat[self.rng.randrange(value.size)] = self.rng.choice([np.nan, np.inf, 1e300])
        elif action == "shape" and value.size:
            value = value.reshape(-1)[: self.rng.randint(0, value.size - 1)]
        elif action == "type":
            value = value.astype(self.rng.choice([np.int8, np.float32, np.int64, np.bool_]))
        elif action == "cut" and value.ndim and value.size:
            value = np.concatenate([value, value[:1]])
        elif action == "drop":
            del arrays[key]
            value = None
        elif action == "index" and value.dtype.kind in "iu" and value.size:
            value = value.astype(np.int64)  # room for the planted index
            value.flat[self.rng.randrange(value.size)] = self.rng.choice([-1, 10**9, 2**40])
        else:
            other = _value(self.rng)
            value = np.zeros(3) if isinstance(other, dict) else np.asarray(other)
        if value is not None:
            arrays[key] = value
        fresh = build_simulation(case)
        try:
            restore_checkpoint(fresh, arrays)
        except ValueError:
            return "refused"
        for _ in range(2):
            try:
                fresh.step()
            except SimulationError:
                return "stopped by a health check"
        return "accepted"

    def _base_checkpoint(self):
        if self._checkpoint is None:
            case = case_from_text(TINY)
            sim = build_simulation(case)
            for _ in range(3):
                sim.step()
            with tempfile.TemporaryDirectory() as folder:
                arrays = read_checkpoint(write_checkpoint(folder, sim))
            self._checkpoint = (case, arrays)
        return self._checkpoint

    def _case(self, load):
        try:
            case = load()
        except CaseError:
            return "refused"
        return _try_run(case, self.largest)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=10000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--largest", type=int, default=5000,
                        help="run accepted cases of at most this many particles")
    args = parser.parse_args(argv)
    fuzzer = Fuzzer(random.Random(args.seed), args.largest)
    kinds = {"case table": fuzzer.case_table, "case text": fuzzer.case_text,
             "override": fuzzer.override, "study file": fuzzer.study,
             "checkpoint": fuzzer.checkpoint}
    counts = {kind: Counter() for kind in kinds}
    names = list(kinds)
    for k in range(args.count):
        kind = names[k % len(names)]
        state = fuzzer.rng.getstate()
        try:
            outcome = kinds[kind]()
        except Exception:  # noqa: BLE001 - the point: anything else is a crash to report
            outcome = "crash"
            sys.stderr.write(f"crash in {kind} (input {k}, seed {args.seed}, generator state "
                             f"hash {hash(str(state)) & 0xffffffff:08x}):\n"
                             f"{traceback.format_exc(limit=4)}\n")
        counts[kind][outcome] += 1
        if (k + 1) % 500 == 0:
            sys.stderr.write(f"{k + 1} inputs\n")
    outcomes = ["accepted", "accepted, not run", "refused", "stopped by a health check", "crash"]
    print(f"# {args.count} inputs, seed {args.seed}")
    print("| input | " + " | ".join(outcomes) + " |")
    print("|---|" + "---|" * len(outcomes))
    for kind in names:
        print(f"| {kind} | " + " | ".join(str(counts[kind][o]) for o in outcomes) + " |")
    total = sum((counts[k] for k in names), Counter())
    print("| all | " + " | ".join(str(total[o]) for o in outcomes) + " |")
    return 1 if total["crash"] else 0


if __name__ == "__main__":
    raise SystemExit(main())
