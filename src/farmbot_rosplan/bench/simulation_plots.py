"""Clustered, stacked bar plots of the simulation experiment (thesis Figs 35 and 36).

One figure per garden: a cluster per domain/planner pair, a bar per
repetition, stacked: cost (move actions), the rest of dispatching and
execution, planner time, other time.
"""
from __future__ import annotations

import csv
from pathlib import Path
from typing import Dict, List

STACK = (("move", "Cost (move actions)", "#ff7f0e"), ("rest", "Execution time (excl. cost)", "#1f77b4"),
         ("planner_time", "Time taken by planner", "#2ca02c"), ("other", "Other time", "#d62728"))


def _rows(csv_path: Path) -> List[Dict]:
    if not csv_path.exists():
        return []
    with open(csv_path, newline="") as f:
        return [r for r in csv.DictReader(f) if r.get("total_time")]


def plot_simulation(csv_path: Path, out: Path) -> List[Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = _rows(csv_path)
    written: List[Path] = []
    for figno, garden in ((35, "small"), (36, "large")):
        mine = [r for r in rows if r["garden"] == garden]
        if not mine:
            continue
        pairs = list(dict.fromkeys((r["domain"], r["planner"]) for r in mine))
        fig, ax = plt.subplots(figsize=(max(6, 2.2 * len(pairs)), 5))
        x = 0.0
        ticks, labels = [], []
        for domain, planner in pairs:
            reps = sorted((r for r in mine if (r["domain"], r["planner"]) == (domain, planner)),
                          key=lambda r: int(r["repetition"]))
            start = x
            for r in reps:
                bottom = 0.0
                for key, label, color in STACK:
                    value = float(r.get(key) or 0.0)
                    ax.bar(x, value, bottom=bottom, color=color, width=0.8,
                           label=label if (domain, planner) == pairs[0] and r is reps[0] else None)
                    bottom += value
                x += 1
            ticks.append((start + x - 1) / 2)
            labels.append(f"{planner}\n({domain})")
            x += 1
        ax.set_xticks(ticks)
        ax.set_xticklabels(labels)
        ax.set_ylabel("total time (s; execution in simulated s)")
        ax.set_title(f"Fig. {figno}: simulation on the {garden} garden ({len(mine)} runs)")
        ax.legend(loc="upper right", fontsize="small")
        written += _save(fig, out / f"fig{figno}_simulation_{garden}")
    return written


def plot_moisture(csv_paths: List[Path], out: Path, garden: str = "small") -> List[Path]:
    """Issue 21's figure: per domain/planner pair on ``garden``, each run's water stress
    (plant-seconds below threshold) and water poured (ml), side by side; from bench_simulation's
    runs.csv files (several, e.g. one per planner)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [r for p in csv_paths for r in _rows(Path(p)) if r["garden"] == garden and r.get("stress_plant_s")]
    if not rows:
        return []
    pairs = list(dict.fromkeys((r["domain"], r["planner"]) for r in rows))
    fig, axes = plt.subplots(1, 2, figsize=(max(8, 2.4 * len(pairs)), 4.5))
    for ax, key, label in ((axes[0], "stress_plant_s", "water stress (plant-s below threshold)"),
                           (axes[1], "water_ml", "water poured (ml)")):
        for i, (domain, planner) in enumerate(pairs):
            values = [float(r[key]) for r in rows if (r["domain"], r["planner"]) == (domain, planner)]
            ax.bar([i + (k - (len(values) - 1) / 2) * 0.25 for k in range(len(values))], values, width=0.22,
                   color="#1f77b4" if key == "stress_plant_s" else "#2ca02c")
        ax.set_xticks(range(len(pairs)))
        ax.set_xticklabels([f"{d}\n{p}" for d, p in pairs], fontsize="small")
        ax.set_ylabel(label)
    fig.suptitle(f"Moisture as a number: the {garden} garden, a bar per run")
    return _save(fig, out / f"moisture_{garden}")


def _save(fig, stem: Path) -> List[Path]:
    """``fig`` as STEM.png and STEM.svg, then closed."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    paths = [stem.with_name(f"{stem.name}.{ext}") for ext in ("png", "svg")]
    for path in paths:
        fig.savefig(path)
    plt.close(fig)
    return paths
