#!/usr/bin/env python3
"""Our planners against OMPL's on the same abstract problems, timed in the same minutes.

Each problem file (benches/problems/*.json, docs/planning-problems.md) is solved by
  - ours: `mammoth bench planners --problem FILE` (one trial at a time, one thread), and
  - OMPL's: benches/peers/ompl_peer.cpp, the same problem built in OMPL 1.5 (Debian's
    libompl-dev) with a compiled validity checker, built by benches/peers/build_ompl_peer.sh.
For each planner (FMT* and BFMT* at each sample count; RRT*, Informed RRT* and BIT* to the time
limit) the two alternate in rounds (OMPL first in even rounds, ours first in odd ones), each
round running `--trials` seeded trials on each side. Printed per planner: success rate, median
time to the first and to the final solution, median cost with its interquartile range, and the
ratios ours / OMPL's (the median of the rounds' ratios of medians), and how the costs compare:
"same" when the medians differ by at most the larger interquartile range, else "lower" or
"higher". At equal samples (FMT*, BFMT*) the costs should be the same; at equal time (the
anytime planners) a faster planner may reach a lower one. Every run's log is kept
in OMPL's benchmark format under --out (OMPL's own Benchmark class writes the peer's); where
the `ompl` Python package is installed they are loaded into one database, --out/benchmark.db,
with OMPL's ompl_benchmark_statistics (Planner Arena reads it).

Usage: benches/peers/ompl_peer.py [--problems FILE...] [--samples 1000,4000]
           [--planners fmt,bfmt] [--anytime rrtstar,informed-rrtstar,bitstar]
           [--time-limit 2] [--trials 5] [--rounds 3] [--out DIR] [--json FILE]
Exit 0; 1 if a batch planner's costs are not the same, an anytime planner's are higher than
OMPL's, or a side never succeeds; 2 on bad input.
"""

import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
PROBLEMS = sorted((ROOT / "benches" / "problems").glob("*.json"))
LABELS = {
    "fmt": "FMT*",
    "bfmt": "BFMT*",
    "rrtstar": "RRT*",
    "informed-rrtstar": "Informed RRT*",
    "bitstar": "BIT*",
}
BATCH = ("fmt", "bfmt")


def bad_input(message: str) -> None:
    print(f"ompl_peer.py: {message}", file=sys.stderr)
    sys.exit(2)


def planner_list(text: str) -> list:
    names = [p.strip() for p in text.split(",") if p.strip()]
    for n in names:
        if n not in LABELS:
            raise argparse.ArgumentTypeError(f"'{n}' is not one of {', '.join(LABELS)}")
    return names


def count_list(text: str) -> list:
    try:
        counts = [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a list of whole numbers")
    if not counts or any(n < 2 or n > 200_000 for n in counts):
        raise argparse.ArgumentTypeError("sample counts run from 2 to 200,000")
    return counts


def positive(kind):
    def parse(text: str):
        try:
            v = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"'{text}' is not a number")
        if v <= 0:
            raise argparse.ArgumentTypeError(f"{text} must be > 0")
        return v

    return parse


def ours(args, problem: Path, planner: str, samples, first_seed: int, out: Path) -> list:
    """`mammoth bench planners` for one planner: its runs.csv rows as dicts."""
    cmd = [
        str(args.mammoth), "bench", "planners", "--problem", str(problem),
        "--planners", planner, "--trials", str(args.trials),
        "--first-seed", str(first_seed), "--jobs", "1", "--threads", "1",
        "--out", str(out),
    ]
    if samples is not None:
        cmd += ["--samples", str(samples)]
    else:
        cmd += ["--time-limit", str(args.time_limit)]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{' '.join(cmd)}\n{done.stderr}")
    rows = []
    with open(out / "runs.csv") as f:
        for r in csv.DictReader(f):
            solved = r["success"] == "true"
            rows.append({
                "success": solved,
                "cost": float(r["cost"]) if solved else None,
                "time_s": float(r["time_s"]),
                "first_solution_s": float(r["first_solution_s"]) if solved else None,
            })
    return rows


def theirs(args, problem: Path, planner: str, samples, seed: int, log: Path) -> list:
    """The OMPL peer for one planner: its JSON lines."""
    cmd = [
        str(args.peer), str(problem), "--planner", planner, "--trials", str(args.trials),
        "--seed", str(seed), "--log", str(log),
    ]
    cmd += ["--samples", str(samples)] if samples is not None else ["--time-limit", str(args.time_limit)]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{' '.join(cmd)}\n{done.stderr}")
    return [json.loads(line) for line in done.stdout.splitlines() if line.strip()]


def median(values):
    return statistics.median(values) if values else float("nan")


def iqr(values):
    if len(values) < 2:
        return 0.0
    q = statistics.quantiles(values, n=4, method="inclusive")
    return q[2] - q[0]


def summary(runs: list) -> dict:
    solved = [r for r in runs if r["success"]]
    costs = [r["cost"] for r in solved]
    return {
        "runs": len(runs),
        "success": len(solved) / max(len(runs), 1),
        "first_s": median([r["first_solution_s"] for r in solved]),
        "final_s": median([r["time_s"] for r in runs]),
        "cost": median(costs),
        "cost_iqr": iqr(costs),
    }


def ratio(a: float, b: float) -> float:
    return a / b if b > 0 and a == a and b == b else float("nan")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--problems", nargs="+", type=Path, default=PROBLEMS)
    p.add_argument("--planners", type=planner_list, default=["fmt", "bfmt"])
    p.add_argument("--anytime", type=planner_list, default=[])
    p.add_argument("--samples", type=count_list, default=[1000, 4000])
    p.add_argument("--time-limit", type=positive(float), default=2.0)
    p.add_argument("--trials", type=positive(int), default=5)
    p.add_argument("--rounds", type=positive(int), default=3)
    p.add_argument("--mammoth", type=Path, default=TARGET / "release" / "mammoth")
    p.add_argument("--peer", type=Path, default=None, help="default: build it")
    p.add_argument("--out", type=Path, default=TARGET / "ompl-peer")
    p.add_argument("--json", type=Path, default=None, help="write the table's numbers here")
    args = p.parse_args()
    for f in args.problems:
        if not f.is_file():
            bad_input(f"{f}: no such problem file")
    if not args.mammoth.is_file():
        bad_input(f"{args.mammoth}: no mammoth binary (cargo build --release)")
    if args.peer is None:
        built = subprocess.run([str(ROOT / "benches" / "peers" / "build_ompl_peer.sh")],
                               capture_output=True, text=True)
        if built.returncode != 0:
            sys.exit(f"build_ompl_peer.sh failed:\n{built.stderr}")
        args.peer = Path(built.stdout.strip().splitlines()[-1])

    configs = [(pl, n) for pl in args.planners if pl in BATCH for n in args.samples]
    configs += [(pl, None) for pl in args.planners + args.anytime if pl not in BATCH]
    rows, logs, failed = [], [], False
    for problem in args.problems:
        name = problem.stem
        for planner, samples in configs:
            tag = planner + (f"-n{samples}" if samples else "")
            sides = {"ours": [], "ompl": []}
            round_ratios = {"first": [], "final": []}
            for r in range(args.rounds):
                base = args.out / name / tag / f"round-{r}"
                base.mkdir(parents=True, exist_ok=True)
                log = base / "ompl.log"
                order = ["ompl", "ours"] if r % 2 == 0 else ["ours", "ompl"]
                got = {}
                for side in order:
                    if side == "ompl":
                        got[side] = theirs(args, problem, planner, samples, r + 1, log)
                    else:
                        got[side] = ours(args, problem, planner, samples, r * args.trials, base / "ours")
                logs += [log, base / "ours" / "benchmark.log"]
                a, b = summary(got["ours"]), summary(got["ompl"])
                round_ratios["first"].append(ratio(a["first_s"], b["first_s"]))
                round_ratios["final"].append(ratio(a["final_s"], b["final_s"]))
                for side in sides:
                    sides[side] += got[side]
            a, b = summary(sides["ours"]), summary(sides["ompl"])
            spread = max(a["cost_iqr"], b["cost_iqr"])
            if abs(a["cost"] - b["cost"]) <= spread:
                verdict = "same"
            else:
                verdict = "lower" if a["cost"] < b["cost"] else "higher"
            wrong = verdict != "same" if planner in BATCH else verdict == "higher"
            failed |= wrong or a["success"] == 0 or b["success"] == 0
            rows.append({
                "problem": name, "planner": planner, "samples": samples,
                "ours": a, "ompl": b, "cost": verdict, "as_expected": not wrong,
                "ratio_first": ratio(a["first_s"], b["first_s"]),
                "ratio_final": ratio(a["final_s"], b["final_s"]),
                "ratio_first_rounds": median([x for x in round_ratios["first"] if x == x]),
                "ratio_final_rounds": median([x for x in round_ratios["final"] if x == x]),
                "ratio_cost": ratio(a["cost"], b["cost"]),
            })

    head = (f"{'problem':<14} {'planner':<14} {'n':>6}  {'success':>11}  {'first s':>17}  "
            f"{'final s':>17}  {'cost (IQR)':>27}  {'ours/OMPL first':>15} {'final':>6} "
            f"{'cost':>5}  our cost")
    print(f"{args.trials} trials x {args.rounds} rounds per side; ours | OMPL")
    print(head)
    for row in rows:
        a, b = row["ours"], row["ompl"]
        n = row["samples"] or "-"
        print(
            f"{row['problem']:<14} {LABELS[row['planner']]:<14} {n:>6}  "
            f"{a['success']:>4.0%} | {b['success']:>4.0%}  "
            f"{a['first_s']:>7.4f} | {b['first_s']:<7.4f}  "
            f"{a['final_s']:>7.4f} | {b['final_s']:<7.4f}  "
            f"{a['cost']:>6.3f} ({a['cost_iqr']:.3f}) | {b['cost']:.3f} ({b['cost_iqr']:.3f})  "
            f"{row['ratio_first_rounds']:>15.3f} {row['ratio_final_rounds']:>6.3f} "
            f"{row['ratio_cost']:>5.3f}  {row['cost']}{'' if row['as_expected'] else ' (!)'}"
        )
    print("ratios: median of the rounds' ratios of medians")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    try:
        import ompl.ompl_benchmark_statistics  # noqa: F401

        db = args.out / "benchmark.db"
        db.unlink(missing_ok=True)
        done = subprocess.run(
            [sys.executable, "-m", "ompl.ompl_benchmark_statistics", *map(str, logs), "-d", str(db)],
            capture_output=True, text=True)
        if done.returncode != 0:
            sys.exit(f"ompl_benchmark_statistics:\n{done.stderr}")
        print(f"wrote {db} ({len(logs)} logs, both sides)")
    except ImportError:
        print(f"logs under {args.out} (pip install ompl to load them into one database)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
