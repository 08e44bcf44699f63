"""The report of a sweep: figures of the chosen metrics against each varied
field (one series per method), and sentences computed from the rows: where
each method keeps the task and the wheels on the ground."""

import json
import math
from collections import Counter, defaultdict

from diagrams.report.plots import plt, save_figure

# The metrics drawn (those present in the rows), with their units.
REPORT_METRICS = {"rms_position_error_late": "m", "peak_torque": "N m",
                  "torque_chatter": "N m", "min_support_force": "N"}


def _text(value):
    return json.dumps(value) if isinstance(value, (list, dict)) else f"{value:g}" if isinstance(
        value, float) else str(value)


def _numeric(values):
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def series_field(fields, runs):
    """The field whose values name the series: the first varied field with
    string values (base, controller), or None."""
    for field in fields:
        if all(isinstance(run.values[field], str) for run in runs):
            return field
    return None


def keeps_task(row, tolerance):
    """Completed with rms_position_error_late below tolerance (m)."""
    return row["completed"] is True and row.get("rms_position_error_late", math.inf) < tolerance


def keeps_wheels(row):
    """Completed (so no lift-off) with every support force positive."""
    return row["completed"] is True and row.get("min_support_force", -math.inf) > 0.0


def _breakdown(runs, rows, field, test):
    """'v1: k/n, v2: k/n' of a test over the runs, by the value of field."""
    counts = defaultdict(lambda: [0, 0])
    for run, row in zip(runs, rows):
        c = counts[_text(run.values[field])]
        c[0] += bool(test(row))
        c[1] += 1
    return ", ".join(f"{v}: {k}/{n}" for v, (k, n) in counts.items())


def _claim(name, what, runs, rows, fields, test):
    kept = sum(bool(test(row)) for row in rows)
    text = f"**{name}** {what} in {kept} of {len(rows)} runs"
    parts = [f"by {field} {_breakdown(runs, rows, field, test)}" for field in fields
             if len({_text(run.values[field]) for run in runs}) > 1]
    return text + (f" ({'; '.join(parts)})." if parts else ".")


def _stops(rows):
    """'2 lift_off, 1 exception' of the runs that did not complete."""
    kinds = Counter(row["event"].split(":")[0] or "incomplete" for row in rows
                    if row["completed"] is not True)
    return ", ".join(f"{n} {k}" for k, n in kinds.most_common())


def _pairs(runs, rows, series, fields, test):
    """Runs with the same other values under both of two methods: counts of
    (both, only the first, only the second, neither)."""
    names = list(dict.fromkeys(run.values[series] for run in runs))
    cells = defaultdict(dict)
    for run, row in zip(runs, rows):
        key = tuple(_text(run.values[f]) for f in fields)
        cells[key][run.values[series]] = bool(test(row))
    both = [c for c in cells.values() if len(c) == 2]
    a, b = names
    return (sum(c[a] and c[b] for c in both), sum(c[a] and not c[b] for c in both),
            sum(c[b] and not c[a] for c in both), sum(not (c[a] or c[b]) for c in both),
            len(both))


def _holds_by(runs, rows, series, field, test):
    """'v1: A, B; v2: none' — the methods that pass `test` in every run at each
    value of `field`."""
    counts = defaultdict(lambda: defaultdict(lambda: [0, 0]))
    for run, row in zip(runs, rows):
        c = counts[_text(run.values[field])][run.values[series]]
        c[0] += bool(test(row))
        c[1] += 1
    return "; ".join(
        f"{value}: " + (", ".join(name for name, (k, n) in methods.items() if k == n) or "none")
        for value, methods in counts.items())


def _late_ranges(runs, rows, field):
    """'v1: a–b mm (k runs); v2: none completed' — the range of
    rms_position_error_late over the completed runs at each value of field."""
    values = defaultdict(list)
    for run, row in zip(runs, rows):
        late = row.get("rms_position_error_late", math.nan)
        values[_text(run.values[field])].append(
            late if row["completed"] is True and math.isfinite(late) else None)
    parts = []
    for value, lates in values.items():
        done = [v for v in lates if v is not None]
        parts.append(f"{value}: " + (f"{1e3 * min(done):.3g}–{1e3 * max(done):.3g} mm "
                                     f"({len(done)} of {len(lates)} completed)" if done
                                     else "none completed"))
    return "; ".join(parts)


def _median(values):
    v = sorted(values)
    return math.nan if not v else 0.5 * (v[(len(v) - 1) // 2] + v[len(v) // 2])


def wheel_sentences(runs, rows, series, fields):
    """For each method: at the settings (same other values) where another
    method does not keep the wheels on the ground, how often this one does,
    and the median ratio of its rms_position_error_late to each other
    method's where both complete (its cost in tracking)."""
    cells = defaultdict(dict)
    for run, row in zip(runs, rows):
        cells[tuple(_text(run.values[f]) for f in fields)][run.values[series]] = row
    names = list(dict.fromkeys(run.values[series] for run in runs))
    lines = []
    for name in names:
        lifted = [c for c in cells.values() if name in c and any(
            not keeps_wheels(r) for other, r in c.items() if other != name)]
        if lifted:
            kept = sum(keeps_wheels(c[name]) for c in lifted)
            lines.append(f"Where another method lifts a wheel or stops ({len(lifted)} "
                         f"settings), **{name}** keeps the wheels on the ground in {kept}.")
        for other in names:
            if other == name:
                continue
            ratios = [c[name]["rms_position_error_late"] / c[other]["rms_position_error_late"]
                      for c in cells.values() if name in c and other in c
                      and keeps_task(c[name], math.inf) and keeps_task(c[other], math.inf)
                      and c[other].get("rms_position_error_late", 0.0) > 0.0]
            if ratios and "hqp" in name:
                lines.append(f"{name} against {other} where both complete ({len(ratios)} "
                             f"settings): median ratio of rms_position_error_late "
                             f"{_median(ratios):.3g} (above 1: {name} tracks worse).")
    if any("hqp" in n for n in names):
        lines.append("The hierarchical QP's N_i ≥ N_min is a constraint on its nominal model "
                     "(as DLS-GPM's model, it does not know an unmodelled payload): with a "
                     "payload it bounds the predicted, not the actual, support forces; it has "
                     "no integral action, so a payload also costs it tracking (not a fair "
                     "comparison of tracking with the integral and learning methods).")
    return lines


def sweep_sentences(sweep, runs, rows):
    """The report's sentences: per method, where it keeps the task and the
    wheels on the ground; for two methods, the same settings compared."""
    fields = list(runs[0].values)
    series = series_field(fields, runs)
    others = [f for f in fields if f != series]
    groups = defaultdict(list)
    for run, row in zip(runs, rows):
        groups[run.values[series] if series else "all runs"].append((run, row))
    tol = sweep.task_tolerance
    task = lambda row: keeps_task(row, tol)  # noqa: E731
    wheels = any("min_support_force" in row for row in rows)
    lines = [f"Keeps the task: the run completes with rms_position_error_late (last half) "
             f"below {tol:g} m."
             + (" Keeps the wheels on the ground: the run completes (no lift-off) with "
                "min_support_force > 0." if wheels else "")]
    for name, members in groups.items():
        g_runs, g_rows = [m[0] for m in members], [m[1] for m in members]
        lines.append(_claim(name, "keeps the task", g_runs, g_rows, others, task))
        if wheels:
            lines.append(_claim(name, "keeps the wheels on the ground", g_runs, g_rows,
                                others, keeps_wheels))
        stops = _stops(g_rows)
        if stops:
            lines.append(f"{name}: runs that did not complete: {stops}.")
        for field in others:
            if len({_text(run.values[field]) for run in g_runs}) > 1:
                lines.append(f"{name}: rms_position_error_late of its completed runs by "
                             f"{field}: {_late_ranges(g_runs, g_rows, field)}.")
    if series and len(groups) >= 2:
        for field in others:
            if len({_text(run.values[field]) for run in runs}) > 1:
                lines.append(f"Which keeps the task in every run, by {field}: "
                             f"{_holds_by(runs, rows, series, field, task)}.")
    if series and len(groups) == 2:
        a, b = groups
        tests = [("keeps the task", task)] + ([("keeps the wheels on the ground",
                                                keeps_wheels)] if wheels else [])
        for what, test in tests:
            both, only_a, only_b, neither, n = _pairs(runs, rows, series, others, test)
            if n:
                lines.append(f"Same settings, {n} in all ({what}): both in {both}, only {a} "
                             f"in {only_a}, only {b} in {only_b}, neither in {neither}.")
    if series and len(groups) >= 2 and wheels:
        lines += wheel_sentences(runs, rows, series, others)
    return lines


def plot_sweep(sweep_id, runs, rows, out_dir, tolerance):
    """One figure per metric present: the metric against each varied field,
    a series per method (markers for every run, × for runs that stopped
    early, a line through the mean at each value; dotted: the task
    tolerance (m) and zero support force). Returns the paths."""
    fields = list(runs[0].values)
    series = series_field(fields, runs)
    xs = [f for f in fields if f != series] or fields
    names = list(dict.fromkeys(run.values[series] for run in runs)) if series else [None]
    paths = []
    for metric, unit in REPORT_METRICS.items():
        if not any(metric in row for row in rows):
            continue
        fig, axes = plt.subplots(1, len(xs), figsize=(4.2 * len(xs), 3.4), squeeze=False)
        for ax, field in zip(axes[0], xs):
            values = [run.values[field] for run in runs]
            numeric = _numeric(values)
            ticks = list(dict.fromkeys(_text(v) for v in values))
            for i, name in enumerate(names):
                color = f"C{i}"
                points = [(v if numeric else ticks.index(_text(v)), row.get(metric, math.nan),
                           row["completed"] is True)
                          for run, row, v in zip(runs, rows, values)
                          if series is None or run.values[series] == name]
                done = [(x, y) for x, y, ok in points if ok]
                stopped = [(x, y) for x, y, ok in points if not ok]
                if done:
                    ax.plot(*zip(*done), "o", color=color, alpha=0.45, ms=4)
                if stopped:
                    ax.plot(*zip(*stopped), "x", color=color, ms=6)
                by_x = defaultdict(list)
                for x, y, _ in points:
                    by_x[x].append(y)
                line = sorted((x, sum(ys) / len(ys)) for x, ys in by_x.items())
                ax.plot(*zip(*line), "-", color=color, label=name or "mean")
            if not numeric:
                ax.set_xticks(range(len(ticks)), ticks, rotation=15, fontsize=7)
            ax.set(xlabel=field, ylabel=f"{metric} ({unit})")
            ax.grid(alpha=0.3)
        bound = {"min_support_force": 0.0, "rms_position_error_late": tolerance}.get(metric)
        if bound is not None:  # lift-off; the task tolerance
            for ax in axes[0]:
                ax.axhline(bound, color="r", ls=":", lw=1)
        axes[0][0].legend(fontsize=7, title=series)
        fig.suptitle(f"{sweep_id}: {metric} (× stopped early)", fontsize=9)
        paths.append(save_figure(fig, out_dir / f"sweep_{metric}.png"))
    return paths


def write_sweep_report(sweep_id, sweep, runs, rows, out_dir, plots=True):
    """Writes out_dir/sweep_report.md (and its figures); returns its path."""
    figures = plot_sweep(sweep_id, runs, rows, out_dir, sweep.task_tolerance) if plots else []
    fields = list(runs[0].values)
    completed = sum(row["completed"] is True for row in rows)
    lines = [f"# Sweep {sweep_id}", "", sweep.description, "",
             f"{len(rows)} runs ({completed} completed): the grid over "
             f"{', '.join(sweep.vary) or 'no field'}"
             + (f" × {sweep.samples.n} samples of {', '.join(sweep.samples.fields)} "
                f"(seed {sweep.samples.seed})" if sweep.samples.n else "")
             + (f", {sweep.duration:g} s each" if sweep.duration else "")
             + ". Per run: `runs/<run_id>.npz`; every metric: `sweep.csv`.", ""]
    lines += [f"- {s}" for s in sweep_sentences(sweep, runs, rows)] + [""]
    lines += [f"![{p.stem}]({p.name})" for p in figures] + [""]
    shown = [m for m in REPORT_METRICS if any(m in row for row in rows)]
    lines.append("| run_id | " + " | ".join(fields + ["stop"] + shown) + " |")
    lines.append("|---" * (len(fields) + len(shown) + 2) + "|")
    for run, row in zip(runs, rows):
        cells = [run.run_id] + [_text(run.values[f]) for f in fields]
        cells.append(row["event"].split(":")[0] if row["event"] else "")
        cells += [f"{row[m]:.4g}" if isinstance(row.get(m), float) else "" for m in shown]
        lines.append("| " + " | ".join(cells) + " |")
    path = out_dir / "sweep_report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
