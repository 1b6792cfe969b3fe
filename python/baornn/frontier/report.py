"""The frontier's report: rows per point, the conclusions, and the files (Markdown, CSV,
JSON, PNG)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from .planning import GOAL_G, GOAL_US, SETTLE, SOLVERS, TRAJECTORIES, Budget

def summarise(records, goal_g=GOAL_G, goal_us=GOAL_US):
    """One row per point (preset, Ts, solver, budget), in the order of first appearance:
    the per-path settled mean g (mean over seeds) and their mean, the CPU and wall time per
    tick (means over the runs), evaluations per tick, and whether the goal is met."""
    groups = {}
    for r in records:
        groups.setdefault((r["preset"], r["ts"], r["solver"], r["budget"]), []).append(r)
    rows = []
    for (preset, ts, solver, budget), runs in groups.items():
        row = {
            "preset": preset, "ts": ts, "solver": solver, "budget": budget,
            "label": _label(solver, budget, runs[0]["params"]),
            "runs": len(runs),
            "seeds": sorted({r["seed"] for r in runs}),
        }
        per_path = []
        for name in TRAJECTORIES:
            mine = [r for r in runs if r["trajectory"] == name]
            if not mine:
                raise ValueError(f"records: point {solver} {budget} has no run on the {name}")
            g = float(np.mean([r["settled_mean_g"] for r in mine]))
            row[f"settled_mean_g_{name}"] = g
            row[f"cpu_us_per_tick_{name}"] = float(np.mean([r["cpu_us_per_tick"] for r in mine]))
            per_path.append(g)
        row["settled_mean_g"] = float(np.mean(per_path))
        row["worst_path_settled_mean_g"] = float(max(per_path))
        row["best_path_settled_mean_g"] = float(min(per_path))
        row["worst_run_settled_mean_g"] = float(max(r["settled_mean_g"] for r in runs))
        ticks = sum(r["ticks"] for r in runs)
        row["cpu_us_per_tick"] = sum(r["cpu_s"] for r in runs) * 1e6 / ticks
        row["wall_us_per_tick"] = sum(r["wall_s"] for r in runs) * 1e6 / ticks
        row["evaluations_per_tick"] = float(np.mean([r["evaluations_per_tick"] for r in runs]))
        row["max_evaluations"] = int(max(r["max_evaluations"] for r in runs))
        row["meets_accuracy"] = row["worst_path_settled_mean_g"] <= goal_g
        row["meets_compute"] = row["cpu_us_per_tick"] <= goal_us
        row["meets_goal"] = row["meets_accuracy"] and row["meets_compute"]
        rows.append(row)
    return rows


def _label(solver, budget, params):
    if solver == "pso" and budget == "default":
        return (f"MATLAB default ({params['swarm_size']} particles, ≤ "
                f"{params['max_iterations']} iterations, stall rule)")
    return Budget(solver, budget).label


def _groups(rows):
    out = {}
    for r in rows:
        out.setdefault((r["preset"], r["ts"]), []).append(r)
    return out


def _g(v):
    return f"{v:.3g} m"


def _us(v):
    return f"{v:.3g} µs"


def best_within(rows, solver, budget, x="cpu_us_per_tick"):
    """The most accurate point of `solver` among `rows` costing at most `budget` (by `x`),
    or None when it has none that cheap."""
    within = [r for r in rows if r["solver"] == solver and r[x] <= budget]
    return min(within, key=lambda r: r["settled_mean_g"]) if within else None


def duel(rows, solver, rival, x="cpu_us_per_tick"):
    """`solver` against `rival` at equal budgets: for every budget B at which both have a
    point (the costs of their points, by `x`, from the dearer of their cheapest points up),
    (B, winner, solver's best within B, rival's best within B). The winner has the lower
    settled mean g (a tie goes to the rival)."""
    mine = [r[x] for r in rows if r["solver"] == solver]
    theirs = [r[x] for r in rows if r["solver"] == rival]
    if not mine or not theirs:
        return []
    floor = max(min(mine), min(theirs))
    out = []
    for b in sorted({v for v in mine + theirs if v >= floor}):
        p, q = best_within(rows, solver, b, x), best_within(rows, rival, b, x)
        out.append((b, solver if p["settled_mean_g"] < q["settled_mean_g"] else rival, p, q))
    return out


def _segments(pairs):
    """Runs of equal winners in `duel` output: [(first budget, last budget, winner,
    [pairs])]."""
    segs = []
    for pair in pairs:
        if segs and segs[-1][2] == pair[1]:
            segs[-1][1] = pair[0]
            segs[-1][3].append(pair)
        else:
            segs.append([pair[0], pair[0], pair[1], [pair]])
    return segs


def _versus(rows, rival, x, unit):
    """A sentence: at which budgets (by `x`) BAORNN beats `rival`."""
    pairs = duel(rows, "baornn", rival, x)
    if not pairs:
        return None
    fmt = _us if unit == "µs" else (lambda v: f"{v:.3g} evaluations")
    name = rival.upper()
    top = max(r[x] for r in rows if r["solver"] in ("baornn", rival))
    parts = []
    for lo, hi, winner, mine in _segments(pairs):
        ratios = [p["settled_mean_g"] / q["settled_mean_g"] for _, _, p, q in mine]
        _, _, p, q = mine[-1]
        span = f"from {fmt(lo)} up" if hi == top else f"from {fmt(lo)} to {fmt(hi)}"
        who = "BAORNN" if winner == "baornn" else name
        parts.append(
            f"{span} {who} is more accurate (BAORNN's g is {min(ratios):.3g}× to "
            f"{max(ratios):.3g}× {name}'s; at {fmt(hi)}: BAORNN {p['label']} "
            f"{_g(p['settled_mean_g'])}, {name} {q['label']} {_g(q['settled_mean_g'])})"
        )
    floor = pairs[0][0]
    cheaper = [r for r in rows if r["solver"] in ("baornn", rival) and r[x] < floor]
    if cheaper:
        only = cheaper[0]["solver"]
        parts.append(
            f"below {fmt(floor)} only {only.upper()} has a point (" + ", ".join(
                f"{r['label']}: {_g(r['settled_mean_g'])} at {fmt(r[x])}" for r in cheaper)
            + ")"
        )
    wins = [pair for pair in pairs if pair[1] == "baornn"]
    verdict = (f"BAORNN beats {name} at {len(wins)} of {len(pairs)} shared budgets"
               if wins else f"BAORNN beats {name} at no shared budget")
    return (f"{verdict} (each solver at its most accurate point within the budget): "
            + "; ".join(parts) + ".")


def _best_by_budget(rows):
    """Segments of CPU budget over which one solver gives the lowest g: [(budget, solver,
    its point, whether it is the only solver with a point that cheap)]."""
    segments = []
    for b in sorted({r["cpu_us_per_tick"] for r in rows}):
        within = [r for r in rows if r["cpu_us_per_tick"] <= b]
        best = min(within, key=lambda r: r["settled_mean_g"])
        alone = len({r["solver"] for r in within}) == 1
        if segments and segments[-1][1] == best["solver"]:
            continue
        segments.append((b, best["solver"], best, alone))
    return segments


def conclusions(rows, goal_g=GOAL_G, goal_us=GOAL_US):
    """The findings, as sentences, from the rows of `summarise`: per preset and Ts, which
    solver is the most accurate at each CPU budget, where BAORNN beats DLS and PSO (by CPU
    time and by evaluations per tick), and which solvers meet the goal (settled mean g ≤
    `goal_g` m on each path with ≤ `goal_us` µs of CPU time per tick)."""
    lines = []
    meets = {}
    versus = {}
    for (preset, ts), group in _groups(rows).items():
        head = f"Ts = {ts:g} s, preset {preset!r}"
        segs = _best_by_budget(group)
        text = "; ".join(
            f"from {_us(b)} {s.upper()} ({r['label']}: {_g(r['settled_mean_g'])}"
            + (", the only solver with a point this cheap)" if alone else ")")
            for b, s, r, alone in segs
        )
        lines.append(f"{head}: most accurate solver within a CPU budget per tick: {text}.")
        for rival in ("dls", "pso"):
            text = _versus(group, rival, "cpu_us_per_tick", "µs")
            if not text:
                continue
            wins = sum(w == "baornn" for _, w, _, _ in duel(group, "baornn", rival))
            shared = len(duel(group, "baornn", rival))
            versus.setdefault(rival, []).append((ts, preset, wins, shared))
            by_evals = duel(group, "baornn", rival, "evaluations_per_tick")
            e_wins = sum(w == "baornn" for _, w, _, _ in by_evals)
            lines.append(
                f"{head}, BAORNN vs {rival.upper()} by CPU time: {text} By evaluations per "
                f"tick BAORNN beats {rival.upper()} at {e_wins} of {len(by_evals)} shared "
                "budgets."
            )
        for solver in SOLVERS:
            mine = [r for r in group if r["solver"] == solver]
            if not mine:
                continue
            ok = [r for r in mine if r["meets_goal"]]
            meets.setdefault(solver, []).append((ts, preset, bool(ok)))
            if ok:
                r = min(ok, key=lambda r: r["cpu_us_per_tick"])
                lines.append(
                    f"{head}: {solver.upper()} meets the goal, cheapest at {r['label']}: worst "
                    f"path {_g(r['worst_path_settled_mean_g'])} at {_us(r['cpu_us_per_tick'])} "
                    f"per tick (" + ", ".join(
                        f"{r2['label']}" for r2 in ok) + " meet it)."
                )
                continue
            cheap = [r for r in mine if r["meets_compute"]]
            accurate = [r for r in mine if r["meets_accuracy"]]
            why = []
            if cheap:
                r = min(cheap, key=lambda r: r["worst_path_settled_mean_g"])
                why.append(f"within {goal_us:g} µs its best is {r['label']} with worst path "
                           f"{_g(r['worst_path_settled_mean_g'])} at {_us(r['cpu_us_per_tick'])}")
            else:
                r = min(mine, key=lambda r: r["cpu_us_per_tick"])
                why.append(f"no budget runs within {goal_us:g} µs (its cheapest, "
                           f"{r['label']}, takes {_us(r['cpu_us_per_tick'])})")
            if accurate:
                r = min(accurate, key=lambda r: r["cpu_us_per_tick"])
                why.append(f"it first reaches {goal_g:g} m on all three paths at {r['label']}, "
                           f"{_us(r['cpu_us_per_tick'])} per tick")
            else:
                r = min(mine, key=lambda r: r["worst_path_settled_mean_g"])
                why.append(f"no budget reaches {goal_g:g} m on all three paths (its best worst "
                           f"path is {_g(r['worst_path_settled_mean_g'])}, {r['label']})")
            lines.append(f"{head}: {solver.upper()} does not meet the goal: " + "; ".join(why) + ".")
    overall = []
    for rival, cases in versus.items():
        name = rival.upper()
        if all(w == 0 for _, _, w, _ in cases):
            overall.append(f"BAORNN beats {name} at no budget where both have a point, at any "
                           "Ts measured")
        elif all(w == n for _, _, w, n in cases):
            overall.append(f"BAORNN beats {name} at every budget where both have a point, at "
                           "every Ts measured")
        else:
            overall.append(f"BAORNN beats {name} at " + ", ".join(
                f"{w} of {n} shared budgets at Ts = {ts:g} s ({p})" for ts, p, w, n in cases))
    if overall:
        lines.append("Overall, by CPU time per tick (each solver at its most accurate point "
                     "within the budget): " + "; ".join(overall) + ".")
    summary = []
    for solver, cases in meets.items():
        yes = [f"Ts = {ts:g} s ({p})" for ts, p, ok in cases if ok]
        no = [f"Ts = {ts:g} s ({p})" for ts, p, ok in cases if not ok]
        if yes and not no:
            summary.append(f"{solver.upper()} meets it at every Ts measured")
        elif yes:
            summary.append(f"{solver.upper()} meets it at {', '.join(yes)} but not at "
                           f"{', '.join(no)}")
        else:
            summary.append(f"{solver.upper()} does not meet it at any Ts measured")
    lines.append(
        f"Goal (settled mean g ≤ {goal_g:g} m on each of the three paths with ≤ {goal_us:g} µs "
        "of CPU time per tick): " + "; ".join(summary) + "."
    )
    return lines


def markdown_table(rows):
    """The frontier as a Markdown table (one row per point)."""
    head = ["Ts (s)", "preset", "solver", "budget", "runs", "evaluations / tick",
            "CPU µs / tick", "wall µs / tick", "settled g, mean of paths (m)"]
    head += [f"{name} (m)" for name in TRAJECTORIES] + ["goal"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        if r["meets_goal"]:
            goal = "yes"
        else:
            missing = [w for w, ok in (("g", r["meets_accuracy"]), ("CPU", r["meets_compute"]))
                       if not ok]
            goal = "no (" + ", ".join(missing) + ")"
        cells = [f"{r['ts']:g}", r["preset"], r["solver"], r["label"], str(r["runs"]),
                 f"{r['evaluations_per_tick']:.1f}", f"{r['cpu_us_per_tick']:.3g}",
                 f"{r['wall_us_per_tick']:.3g}", f"{r['settled_mean_g']:.3g}"]
        cells += [f"{r[f'settled_mean_g_{n}']:.3g}" for n in TRAJECTORIES] + [goal]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


CSV_FIELDS = [
    "preset", "ts", "solver", "budget", "label", "runs", "evaluations_per_tick",
    "max_evaluations", "cpu_us_per_tick", "wall_us_per_tick", "settled_mean_g",
    *[f"settled_mean_g_{n}" for n in TRAJECTORIES],
    "worst_path_settled_mean_g", "worst_run_settled_mean_g",
    *[f"cpu_us_per_tick_{n}" for n in TRAJECTORIES],
    "meets_accuracy", "meets_compute", "meets_goal",
]


def write_outputs(rows, records, lines, out, config, figure=True):
    """Writes frontier.md, frontier.csv, frontier.json and (with `figure`) frontier.png into
    `out`; returns their paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    seeds, pso_seeds = config["seeds"], config["pso_seeds"]
    md = out / "frontier.md"
    md.write_text(
        "# Accuracy against compute: BAORNN, PSO and DLS\n\n"
        f"Built-in iiwa14 on the default cart, the three paper paths, {config['duration']:g} s "
        f"per run, preset(s) {', '.join(config['presets'])}, Ts = "
        f"{', '.join(f'{t:g}' for t in config['ts'])} s. Settled g: the mean of g over the "
        f"ticks at t ≥ {SETTLE:g} s, per path the mean over seeds 0..{seeds - 1} (BAORNN) "
        f"and 0..{pso_seeds - 1} (PSO) or the one run of DLS (deterministic), and the mean "
        "over the three paths. CPU "
        "time: the calling thread's CPU time (`time.thread_time_ns`) around `baornn.track` "
        "divided by the ticks, the solver plus the loop's bookkeeping (one forward kinematics "
        f"costs about {config['forward_kinematics_ns']:.0f} ns here). Goal: settled mean g "
        f"≤ {GOAL_G:g} m on every path with ≤ {GOAL_US:g} µs CPU per tick.\n\n"
        f"Command: `{config['command']}` ({config['runs']} runs, {config['elapsed_s']:.0f} s "
        f"wall, {config['cpu_s']:.0f} s CPU in the runs, {config['jobs']} at a time; "
        f"{config['machine']}).\n\n"
        + markdown_table(rows)
        + "\n\n## Conclusions\n\n"
        + "\n".join(f"- {line}" for line in lines)
        + "\n"
    )
    cs = out / "frontier.csv"
    with cs.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=CSV_FIELDS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    js = out / "frontier.json"
    js.write_text(json.dumps(
        {"config": config, "rows": rows, "conclusions": lines, "runs": records}, indent=2
    ) + "\n")
    paths = [md, cs, js]
    if figure:
        from baornn import plot

        fig = plot.frontier(rows, goal_us=GOAL_US, goal_g=GOAL_G)
        png = out / "frontier.png"
        fig.savefig(png, dpi=110)
        paths.append(png)
    return paths
