"""What a finished run leaves for its user: best parameters, convergence plot, report.

* ``best.yaml``: a model parameter file (``base: simulink`` and the keys that differ),
  accepted by ``geyer-sim simulate --params``, ``geyer-sim launch --param
  params_file:=…`` and the walker node's ``params_file``;
* ``best_controller.yaml`` (when a controller ran): every parameter of the controller, as
  a ROS parameter file (``ros2 run assist_controllers <name> --ros-args --params-file``,
  ``geyer-sim simulate --controller-params``); the same as ``--controller-param`` pairs
  in ``report.md``;
* ``convergence.png``: best and median total per generation, and each variable's path
  (the generation's best candidate, as a fraction of its range);
* ``report.md``: the start and the best side by side, walked again and compared with
  :func:`geyer_sim.analysis.comparison.compare_walks` (``geyer-sim compare``'s figures).
"""

from __future__ import annotations

import math
import statistics
from pathlib import Path
from typing import Any

import yaml

from geyer_sim.model.parameters import load_parameters

from .evaluate import simulate_candidate
from .run import CSV_NAME, OptimizationRun, read_generations
from .spec import OptimizationSpec

BEST_PARAMS_NAME = "best.yaml"
BEST_CONTROLLER_NAME = "best_controller.yaml"
CONVERGENCE_NAME = "convergence.png"
REPORT_NAME = "report.md"


def model_parameter_diff(spec: OptimizationSpec, values: dict[str, float]) -> dict[str, Any]:
    """Flat {key: value} of the candidate's parameters that differ from the simulink variant."""
    params = load_parameters(spec.walk.params, {**spec.walk.overrides, **spec.model_overrides(values)})
    reference = load_parameters("simulink")
    return {k: v for k, v in params.values.items() if reference.values[k] != v}


def _tree(flat: dict[str, Any]) -> dict[str, Any]:
    tree: dict[str, Any] = {}
    for key, value in flat.items():
        node = tree
        *parents, leaf = key.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
    return tree


def write_best_parameters(spec: OptimizationSpec, values: dict[str, float], path: Path,
                          header: str = "") -> Path:
    """``best.yaml`` (module docstring); loads with ``load_parameters(path)``."""
    diff = model_parameter_diff(spec, values)
    lines = [f"# {line}" if line else "#" for line in header.splitlines()]
    body = yaml.safe_dump({"base": "simulink", **_tree(diff)}, sort_keys=False)
    path.write_text("\n".join(lines) + ("\n" if lines else "") + body)
    load_parameters(path)  # what we ship must load
    return path


def controller_values(spec: OptimizationSpec, values: dict[str, float]) -> dict[str, Any]:
    """Every parameter of the SPEC's controller for a candidate: defaults, fixed, varied."""
    from assist_controllers.lib import get_controller_class

    return dict(get_controller_class(spec.walk.controller)(spec.controller_params(values)).params)


def write_best_controller(spec: OptimizationSpec, values: dict[str, float], path: Path) -> Path:
    params = controller_values(spec, values)
    header = (f"# {spec.walk.controller} parameters of the best candidate of {spec.name!r}: a ROS "
              "parameter file (--ros-args --params-file, geyer-sim simulate --controller-params)\n")
    path.write_text(header + yaml.safe_dump({"/**": {"ros__parameters": params}}, sort_keys=False))
    return path


def controller_param_args(params: dict[str, Any], separator: str = "=") -> str:
    return " ".join(f"--controller-param {k}{separator}{_text(v)}" for k, v in params.items())


def _text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, float) else str(value)


def convergence_figure(run: OptimizationRun, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    spec = run.spec
    rows = read_generations(run.out_dir / CSV_NAME)
    gens = sorted({r["generation"] for r in rows})
    best_rows = [min((r for r in rows if r["generation"] == g), key=lambda r: r["total"]) for g in gens]
    medians = [statistics.median(r["total"] for r in rows if r["generation"] == g) for g in gens]
    best_so_far, running = [], math.inf
    for r in best_rows:
        running = min(running, r["total"])
        best_so_far.append(running)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 8), sharex=True)
    ax1.plot(gens, [r["total"] for r in best_rows], ".", color="C0", label="generation best")
    ax1.plot(gens, medians, "-", color="C1", alpha=0.7, label="generation median")
    ax1.plot(gens, best_so_far, "-", color="k", label="best so far")
    finite = sorted(m for m in medians if m < spec.objective.fall_base)
    if finite:  # scale to the walks that did not fall; a few bad generations stay off the top
        top = finite[int(0.9 * (len(finite) - 1))]
        low = min(best_so_far)
        margin = 0.1 * (top - low) + 1e-9
        ax1.set_ylim(low - margin, top + margin)
    ax1.set_ylabel("total objective")
    ax1.set_title(f"{spec.name}: CMA-ES, λ = {spec.cma.population}, {len(spec.variables)} variables "
                  "(medians above the top are off the scale)", fontsize=10)
    ax1.legend(fontsize=8)
    ax1.grid(alpha=0.3)
    for k, var in enumerate(spec.variables):
        ax2.plot(gens, [var.to_unit(r[var.name]) for r in best_rows], "-", lw=1,
                 color=plt.cm.tab20(k % 20), label=var.name.split(".")[-1])
    ax2.set_ylim(-0.02, 1.02)
    ax2.set_ylabel("generation best, fraction of range")
    ax2.set_xlabel("generation")
    ax2.legend(fontsize=6, ncol=3, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def _fmt(value: Any, spec: str = ".4g") -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    return f"{value:{spec}}"


def comparison_markdown(report: dict[str, Any], labels: tuple[str, str]) -> list[str]:
    """Markdown tables of a :func:`compare_walks` report (gait, muscle groups, joint work)."""
    a, b = labels
    lines = [f"| gait | {a} | {b} | change |", "|---|---|---|---|"]
    for key, label in (
        ("metabolic_cost_of_transport_j_per_kg_m", "metabolic CoT, J/(kg·m)"),
        ("metabolic_power_w_per_kg", "metabolic power, W/kg"),
        ("mean_speed_mps", "speed, m/s"), ("stride_time_s", "stride time, s"),
        ("stride_length_m", "stride length, m"), ("cadence_steps_per_min", "cadence, steps/min"),
    ):
        c = report["change"][key]
        lines.append(f"| {label} | {_fmt(c['unassisted'])} | {_fmt(c['assisted'])} | "
                     f"{_fmt(c['delta_percent'], '+.1f')} % |")
    lines += ["", f"| muscles (both legs) | CoT share {a} | CoT share {b} | Σa² {a} | Σa² {b} |",
              "|---|---|---|---|---|"]
    for name, c in {**report["change"]["muscle_types_both_legs"],
                    **report["change"]["muscle_groups_both_legs"]}.items():
        met, a2 = c["metabolic_cost_j_per_kg_m"], c["mean_squared_activation"]
        lines.append(f"| {name} | {_fmt(met['unassisted'], '.3f')} | {_fmt(met['assisted'], '.3f')} | "
                     f"{_fmt(a2['unassisted'], '.4f')} | {_fmt(a2['assisted'], '.4f')} |")
    lines += ["", f"| positive work per stride, J | muscles {a} | muscles {b} | device {a} | device {b} |",
              "|---|---|---|---|---|"]
    for joint, c in report["change"]["joint_work_per_stride_j"].items():
        mp, ap = c["muscle_positive"], c["assist_positive"]
        lines.append(f"| {joint} | {_fmt(mp['unassisted'], '.2f')} | {_fmt(mp['assisted'], '.2f')} | "
                     f"{_fmt(ap['unassisted'], '.2f')} | {_fmt(ap['assisted'], '.2f')} |")
    return lines


def write_report(run: OptimizationRun, path: Path, duration_s: float | None = None) -> Path:
    """``report.md``: the run, the best candidate and start vs best walked again."""
    from geyer_sim.analysis.comparison import compare_walks

    spec = run.spec
    start = {v.name: v.start for v in spec.variables}
    start_result = simulate_candidate(spec, start, duration_s)[0]
    best_result = simulate_candidate(spec, run.best_values, duration_s)[0]
    comparison = compare_walks(start_result, best_result, start_after_s=spec.objective.window_start_s)
    rows = read_generations(run.out_dir / CSV_NAME)
    first_best = min((r["total"] for r in rows if r["generation"] == 0), default=math.nan)
    settings = (
        f"CMA-ES (pycma), λ = {spec.cma.population}, σ₀ = {spec.cma.sigma0:g} of each range, "
        f"seed {spec.cma.seed}; {run.generation} generations, {run.evaluations} walks of "
        f"{spec.walk.duration_s:g} s; stopped: {run.stop_reason or 'generation limit'}; "
        f"optimisation wall time {run.wall_s:.0f} s."
    )
    best = (f"Best total {run.best_total:.5g} (generation {run.best_generation}); "
            f"the first generation's best {first_best:.5g}.")
    lines = [
        f"# Optimisation {spec.name}", "", spec.description.strip(), "", settings, "", best,
        "", "| variable | low | high | start | best |", "|---|---|---|---|---|",
    ]
    for v in spec.variables:
        lines.append(f"| `{v.name}` | {v.low:g} | {v.high:g} | {v.start:.4g} | {run.best_values[v.name]:.4g} |")
    lines += ["", "| term | weight | best candidate |", "|---|---|---|"]
    for t in spec.objective.terms:
        lines.append(f"| {t.column} | {t.weight:g} | {_fmt(run.best_terms.get(t.column))} |")
    lines.append(f"| mean speed, m/s | – | {_fmt(run.best_terms.get('mean_speed_mps'))} |")
    walk_s = duration_s or spec.walk.duration_s

    def fell(result: Any) -> str:
        return f"yes at {result.fall_time_s:.2f} s" if result.fell else "no"

    lines += [
        "", f"## Start vs best, {walk_s:g} s walks, window from {spec.objective.window_start_s:g} s", "",
        f"Start fell: {fell(start_result)}; best fell: {fell(best_result)}.", "",
        *comparison_markdown(comparison, ("start", "best")), "",
        "## Use it", "", "```bash",
        (f"geyer-sim simulate --params {run.out_dir / BEST_PARAMS_NAME} --duration 60"
         + (f" --controller {spec.walk.controller} --controller-params {run.out_dir / BEST_CONTROLLER_NAME}"
            if spec.walk.controller else "")),
        "```",
    ]
    if spec.walk.controller:
        params = controller_values(spec, run.best_values)
        lines += ["", "The controller's parameters as command-line pairs:", "", "```text",
                  controller_param_args(params), "```"]
    path.write_text("\n".join(lines) + "\n")
    return path


def write_outputs(run: OptimizationRun, report_duration_s: float | None = None) -> list[Path]:
    """Every output of a finished run (module docstring); returns the paths written."""
    spec = run.spec
    header = (f"Best candidate of optimisation {spec.name!r} (geyer-sim optimize): total "
              f"{run.best_total:.6g}, generation {run.best_generation}\n"
              + ", ".join(f"{k} {_fmt(v)}" for k, v in run.best_terms.items()))
    paths = [write_best_parameters(spec, run.best_values, run.out_dir / BEST_PARAMS_NAME, header)]
    if spec.walk.controller is not None:
        paths.append(write_best_controller(spec, run.best_values, run.out_dir / BEST_CONTROLLER_NAME))
    paths.append(convergence_figure(run, run.out_dir / CONVERGENCE_NAME))
    paths.append(write_report(run, run.out_dir / REPORT_NAME, report_duration_s))
    return paths
