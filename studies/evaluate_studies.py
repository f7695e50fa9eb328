"""After the optimisation runs: validate, compare and plot the three studies.

    .venv/bin/python studies/evaluate_studies.py speed-variant studies/results/speed_1.35 --variant speed_1.35
    .venv/bin/python studies/evaluate_studies.py speed-variant studies/results/speed_1.6_stage4 --list 3
    .venv/bin/python studies/evaluate_studies.py cot-speed
    .venv/bin/python studies/evaluate_studies.py hilo-check studies/results/ankle_profile [--reference | --robust]
    .venv/bin/python studies/evaluate_studies.py adaptation studies/results/ankle_profile studies/results/adaptation [--reference]

``speed-variant`` walks the run's candidates for 120 s, best total first, and ships the first
that does not fall and keeps its speed band as ``src/geyer_sim/geyer_sim/params/<variant>.yaml``
(a 10 s optimisation cannot see a fall at 60 s; the table printed says which were tried), and
that does not fall with the reference integrator (RK4, 25 µs) either, whose speed may differ
by the accuracy contract's 2 %: a gait that walks only with one integrator's error is not a
result (study (c)'s adapted gains of the old default fell at 16 s with the reference;
``--no-reference`` skips the check).
``cot-speed`` plots the cost of transport of Geyer's gains and of the variants against speed
beside the human values of the literature. ``hilo-check`` walks the best ankle profile with
``benchmarks/assist_sweep.py``'s protocol (45 s, window 12-45 s) beside every sweep point in
the same speed band (``--robust``: a walk counts as in the band only if it does not fall
with the reference integrator either, the rule of ``speed-variant``). ``adaptation`` walks the four conditions of study (c) for 60 s and
plots what changed in the gait and the muscles; its adapted gains are the candidate that
``speed-variant RUN`` (without ``--variant``) chose for the adaptation run, if it was run. Results are docs/optimization_results.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from geyer_sim.analysis.comparison import compare_walks
from geyer_sim.analysis.gait import summarise
from geyer_sim.analysis.gait_cycle import normalise_to_cycle, stance_edges_s
from geyer_sim.analysis.gait_data import from_simulation_result
from geyer_sim.model.parameters import REFERENCE_INTEGRATION, load_parameters
from geyer_sim.model.sensors import JOINT_NAMES, MUSCLE_NAMES
from geyer_sim.model.simulation import Simulation
from geyer_sim.optimize import read_generations, run_from_folder, simulate_candidate
from geyer_sim.optimize.outputs import model_parameter_diff

REPO = Path(__file__).resolve().parents[1]
PARAMS_DIR = REPO / "src" / "geyer_sim" / "geyer_sim" / "params"
FIGURES = REPO / "docs" / "figures"
VARIANTS = ("speed_1.0", "speed_1.35", "speed_1.6")
VALIDATION_S = 120.0
# ACSM's walking equation (ACSM's Guidelines for Exercise Testing and Prescription):
# VO2 = 0.1 mL/(kg·m) × speed + 3.5 mL/(kg·min) rest, for 50-100 m/min (0.83-1.67 m/s);
# net = 0.1 mL O2/(kg·m) × 20.1 J/mL ≈ 2.0 J/(kg·m), the same at every speed of its range.
ACSM_NET_COT = 0.1 * 20.1
ACSM_RANGE_MPS = (50 / 60, 100 / 60)


def with_reference_integration(spec: Any) -> Any:
    """The SPEC with its walks integrated by the reference instead of the default."""
    walk = dataclasses.replace(spec.walk, overrides={**spec.walk.overrides, **REFERENCE_INTEGRATION})
    return dataclasses.replace(spec, walk=walk)


def walk_summary(result: Any) -> dict[str, Any]:
    s = summarise(result)
    return {"fell": s["fell"], "fall_time_s": s["fall_time_s"], "speed_mps": s["mean_speed_mps"],
            "cot": s["metabolic_cost_of_transport_j_per_kg_m"], "stride_s": s["stride_time_s"],
            "stride_m": s["stride_length_m"], "stance_left": s["stance_fraction"]["left"]}


def _fell_cell(s: dict[str, Any]) -> str:
    return f"{s['fall_time_s']:.1f} s" if s["fell"] else "no"


# ---- (a) speed variants ----------------------------------------------------------------
def cmd_speed_variant(args: argparse.Namespace) -> None:
    run = run_from_folder(args.run)
    spec = run.spec
    speed_term = next(t for t in spec.objective.terms if t.kind == "speed")
    band = (speed_term.settings["min_mps"], speed_term.settings["max_mps"])
    rows = [r for r in read_generations(Path(args.run) / "generations.csv") if not r["fell"] and not r["error"]]
    rows.sort(key=lambda r: r["total"])
    walk_s = f"{spec.walk.duration_s:g} s"
    print(f"{spec.name}: {len(rows)} candidates walked {walk_s} without falling; trying the best for {VALIDATION_S:g} s, "
          f"band {band[0]:.2f}-{band[1]:.2f} m/s")
    reference_spec = None if args.no_reference else with_reference_integration(spec)
    print(f"| rank | generation | total ({walk_s}) | fell ({VALIDATION_S:g} s) | speed m/s | CoT J/(kg·m) | stride s "
          "| reference: fell | speed m/s | CoT J/(kg·m) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    seen: set[tuple[float, ...]] = set()
    chosen = None
    for rank, row in enumerate(rows[: args.max_candidates]):
        key = tuple(row[n] for n in spec.variable_names)
        if key in seen:
            continue
        seen.add(key)
        values = {n: row[n] for n in spec.variable_names}
        result = simulate_candidate(spec, values, VALIDATION_S)[0]
        s = walk_summary(result)
        in_band = not s["fell"] and band[0] <= s["speed_mps"] <= band[1]
        ref = None
        if reference_spec is not None and (in_band or args.list):
            ref = walk_summary(simulate_candidate(reference_spec, values, VALIDATION_S)[0])
            # not fallen is the check; the speed may differ by the contract's 2 %
            in_band = in_band and not ref["fell"]
        cells = [_fell_cell(s), f"{s['speed_mps'] or math.nan:.3f}", f"{s['cot'] or math.nan:.3f}",
                 f"{s['stride_s'] or math.nan:.3f}"]
        cells += ["–"] * 3 if ref is None else [_fell_cell(ref), f"{ref['speed_mps'] or math.nan:.3f}",
                                                 f"{ref['cot'] or math.nan:.3f}"]
        print(f"| {rank} | {row['generation']} | {row['total']:.4f} | " + " | ".join(cells) + " |", flush=True)
        if args.list:
            if len(seen) == args.list:
                return
            continue
        if in_band:
            chosen = (rank, row, values, s, ref)
            break
    if args.list:
        return
    if chosen is None:
        print("no candidate walked 120 s in its band: nothing shipped")
        return
    rank, row, values, s, ref = chosen
    (Path(args.run) / "variant.json").write_text(json.dumps(
        {"variant": args.variant, "rank": rank, "generation": row["generation"],
         "candidate": row["candidate"], "total_optimisation_walk": row["total"], "validation_120s": s,
         "reference_120s": ref, "values": values}, indent=2))
    print(f"wrote {Path(args.run) / 'variant.json'}: generation {row['generation']}, candidate {row['candidate']}")
    if not args.variant:
        return
    diff = model_parameter_diff(spec, values)
    header = [
        f"{args.variant}: Geyer & Herr's walker with reflex gains re-optimised for minimum metabolic",
        f"cost of transport at {0.5 * (band[0] + band[1]):g} m/s (study (a) of docs/optimization_results.md).",
        f"Made by: geyer-sim optimize studies/{spec.name}.yaml --out studies/results/{spec.name}",
        f"then: python studies/evaluate_studies.py speed-variant studies/results/{spec.name} --variant {args.variant}",
        f"Candidate: generation {row['generation']}, candidate {row['candidate']} (rank {rank} by {walk_s} total",
        f"{row['total']:.5g}; the first of the ranking that walks {VALIDATION_S:g} s in its speed band).",
        f"{VALIDATION_S:g} s walk: speed {s['speed_mps']:.4f} m/s, CoT {s['cot']:.4f} J/(kg·m), stride {s['stride_s']:.4f} s.",
    ]
    if ref is not None:
        header.append(f"The same with the reference integrator (RK4, 25 µs): speed {ref['speed_mps']:.4f} m/s, "
                      f"CoT {ref['cot']:.4f} J/(kg·m).")
    tree: dict[str, Any] = {"base": "simulink"}
    for key, value in diff.items():
        node = tree
        *parents, leaf = key.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
    path = PARAMS_DIR / f"{args.variant}.yaml"
    path.write_text("\n".join(f"# {line}" for line in header) + "\n" + yaml.safe_dump(tree, sort_keys=False))
    load_parameters(path)
    print(f"wrote {path}")


# ---- (a) cost of transport against speed ------------------------------------------------
def cmd_cot_speed(args: argparse.Namespace) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    points = []
    for name in ("simulink", *VARIANTS):
        try:
            params = load_parameters(name)
        except ValueError as exc:
            print(f"{name}: {exc}")
            continue
        s = walk_summary(Simulation(params).run(VALIDATION_S))
        points.append((name, s))
        print(f"{name:<12} fell {s['fell']}, speed {s['speed_mps']:.3f} m/s, CoT {s['cot']:.3f} J/(kg·m), "
              f"stride {s['stride_s']:.3f} s, {s['stride_m']:.3f} m", flush=True)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for name, s in points:
        marker = "s" if name == "simulink" else "o"
        label = "Geyer's gains" if name == "simulink" else name
        ax.plot(s["speed_mps"], s["cot"], marker, ms=8, label=f"{label} (model, muscles only)")
    ax.hlines(ACSM_NET_COT, *ACSM_RANGE_MPS, colors="k", linestyles="--",
              label="human net CoT, ACSM walking equation")
    ax.set_xlabel("speed, m/s (mean over 3-120 s)")
    ax.set_ylabel("metabolic cost of transport, J/(kg·m)")
    ax.set_xlim(0.8, 1.8)
    ax.set_ylim(0, max(s["cot"] for _, s in points) * 1.2)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Cost of transport against speed, 120 s walks")
    FIGURES.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(FIGURES / "cot_vs_speed.png", dpi=110)
    print(f"wrote {FIGURES / 'cot_vs_speed.png'}")


# ---- (b) the best ankle profile against the sweep -----------------------------------------
def _assist_sweep_module() -> Any:
    spec = importlib.util.spec_from_file_location("assist_sweep", REPO / "benchmarks" / "assist_sweep.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["assist_sweep"] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


def cmd_hilo_check(args: argparse.Namespace) -> None:
    sweep = _assist_sweep_module()
    run = run_from_folder(args.run)
    spec = run.spec
    duration, window = 45.0, 12.0
    params = load_parameters(overrides=REFERENCE_INTEGRATION if args.reference else None)
    baseline = Simulation(params).run(duration)
    base = compare_walks(baseline, baseline, start_after_s=window)["change"]
    v0 = base["mean_speed_mps"]["unassisted"]
    band = (0.97 * v0, 1.03 * v0)
    print(f"integration: {'the reference, RK4 25 µs' if args.reference else 'the default'}")
    print(f"sweep protocol: {duration:g} s walks, window {window:g}-{duration:g} s; unassisted speed "
          f"{v0:.4f} m/s, CoT {base['metabolic_cost_of_transport_j_per_kg_m']['unassisted']:.4f}; "
          f"band ±3 %: {band[0]:.4f}-{band[1]:.4f} m/s")
    rows = []
    best = spec.controller_params(run.best_values)
    candidates = [("optimised (study b)", best)]
    for s in sweep.SWEEPS:
        if s.controller != "time_profile":
            continue
        for value in s.values:
            candidates.append((f"sweep {s.parameter} = {value:g}", {**s.fixed, s.parameter: value}))
    robust = args.robust
    reference_params = load_parameters(overrides=REFERENCE_INTEGRATION) if robust else None
    print("| walk | fell | speed m/s | Δspeed % | in band | CoT J/(kg·m) | ΔCoT % |"
          + (" falls with the reference |" if robust else ""))
    print("|---|---|---|---|---|---|---|" + ("---|" if robust else ""))
    for label, overrides in candidates:
        result, _ = sweep.assisted_walk(params, "time_profile", overrides, duration)
        c = compare_walks(baseline, result, start_after_s=window)
        speed = c["change"]["mean_speed_mps"]["assisted"]
        cot = c["change"]["metabolic_cost_of_transport_j_per_kg_m"]
        fell = c["fall"]["assisted_fell"]
        inside = (not fell) and band[0] <= speed <= band[1]
        ref_cell, ref_fell = "", False
        if robust and inside:  # only a walk in the band can count; the others need no check
            ref = sweep.assisted_walk(reference_params, "time_profile", overrides, duration)[0]
            ref_fell = bool(ref.fell)
            ref_cell = f" {ref.fall_time_s:.1f} s |" if ref_fell else " no |"
        elif robust:
            ref_cell = " – |"
        rows.append((label, inside, cot["assisted"], inside and not ref_fell))
        print(f"| {label} | {'yes' if fell else 'no'} | {speed:.4f} | "
              f"{c['change']['mean_speed_mps']['delta_percent']:+.1f} | {'yes' if inside else 'no'} | "
              f"{cot['assisted']:.4f} | {cot['delta_percent']:+.1f} |{ref_cell}", flush=True)
    print(f"\noptimised profile: {best}")
    verdicts = [(1, "in the band")]
    if robust:
        verdicts.append((3, "in the band and walking with the reference (RK4 25 µs)"))
    for column, meaning in verdicts:
        best_row = rows[0]
        in_band = [r for r in rows[1:] if r[column]]
        beaten = all(best_row[2] <= r[2] for r in in_band)
        print(f"{meaning}: optimum {'yes' if best_row[column] else 'NO'}; CoT {best_row[2]:.4f} vs the best such "
              f"sweep point {min((r[2] for r in in_band), default=math.nan):.4f} ({len(in_band)} of them): "
              f"{'at least as good as every one' if beaten and best_row[column] else 'NOT better than all'}")


# ---- (c) adaptation -------------------------------------------------------------------------
def validated_values(run_dir: str) -> tuple[dict[str, float], str]:
    """The candidate ``speed-variant`` chose in ``run_dir`` (``variant.json``: walks 120 s in
    its band, and with the reference), else the run's best; and which of the two it is."""
    chosen = Path(run_dir) / "variant.json"
    if chosen.exists():
        v = json.loads(chosen.read_text())
        return v["values"], (f"generation {v['generation']}, candidate {v['candidate']} "
                             f"(rank {v['rank']}, validated by speed-variant)")
    run = run_from_folder(run_dir)
    return run.best_values, "the run's best (not validated: no variant.json)"


def _profile_params(run_dir: str) -> dict[str, Any]:
    run = run_from_folder(run_dir)
    return run.spec.controller_params(run.best_values)


def _walk(params: Any, profile: dict[str, Any] | None, duration: float) -> Any:
    sim = Simulation(params)
    if profile is None:
        return sim.run(duration)
    from assist_controllers.lib import as_assist_hook, get_controller_class

    controller = get_controller_class("time_profile")(profile)
    return sim.run(duration, assist=as_assist_hook(controller), control_period_s=controller.control_period_s)


def cmd_adaptation(args: argparse.Namespace) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    integration = REFERENCE_INTEGRATION if args.reference else {}

    def params(variant: str, overrides: dict[str, Any] | None = None) -> Any:
        return load_parameters(variant, {**(overrides or {}), **integration})

    profile = _profile_params(args.profile_run)
    adapted_run = run_from_folder(args.adapted_run)
    adapted_values, adapted_source = validated_values(args.adapted_run)
    if args.unassisted_run:  # another run of study (a)'s SPEC (e.g. another seed), not the shipped variant
        unassisted_run = run_from_folder(args.unassisted_run)
        unassisted_values, unassisted_source = validated_values(args.unassisted_run)
        reoptimised = params("simulink", unassisted_run.spec.model_overrides(unassisted_values))
        reoptimised_label = unassisted_run.spec.name
    else:
        reoptimised, reoptimised_label = params("speed_1.35"), "speed_1.35"
        unassisted_source = "the shipped speed_1.35 variant"
    reoptimised_name = f"unassisted, re-optimised ({reoptimised_label})"
    conditions = {
        "unassisted, Geyer's gains": (params("simulink"), None),
        reoptimised_name: (reoptimised, None),
        "assisted, Geyer's gains": (params("simulink"), profile),
        "assisted, adapted gains": (params("simulink", adapted_run.spec.model_overrides(adapted_values)),
                                    profile),
    }
    results = {name: _walk(p, prof, args.duration) for name, (p, prof) in conditions.items()}
    window = args.window_start
    print(f"{args.duration:g} s walks, figures over {window:g}-{args.duration:g} s; profile {profile}; "
          f"integration: {'the reference, RK4 25 µs' if args.reference else 'the default'}; "
          f"adapted gains: {adapted_source}; re-optimised unassisted gains: {unassisted_source}")
    print("| condition | fell | speed m/s | CoT J/(kg·m) | metabolic power W/kg | stride s | stride m |")
    print("|---|---|---|---|---|---|---|")
    for name, r in results.items():
        s = summarise(r, start_after_s=window)
        cot, speed = s["metabolic_cost_of_transport_j_per_kg_m"], s["mean_speed_mps"]
        fell = f"{s['fall_time_s']:.1f} s" if s["fell"] else "no"
        print(f"| {name} | {fell} | {speed:.4f} | {cot:.4f} | "
              f"{cot * speed:.4f} | {s['stride_time_s']:.4f} | {s['stride_length_m']:.4f} |")
    names = list(results)
    pairs = ((names[1], names[3], "device benefit to the adapted wearer"),
             (names[0], names[2], "device on the unadapted walker (Geyer's gains)"),
             (names[0], names[1], "re-optimisation without device"))
    for a, b, label in pairs:
        c = compare_walks(results[a], results[b], start_after_s=window)["change"]
        cot = c["metabolic_cost_of_transport_j_per_kg_m"]
        groups = c["muscle_groups_both_legs"]
        print(f"\n{label}: {b} vs {a}: CoT {cot['unassisted']:.4f} → {cot['assisted']:.4f} "
              f"({cot['delta_percent']:+.1f} %), speed {c['mean_speed_mps']['delta_percent']:+.1f} %")
        for g in ("hip", "knee", "ankle"):
            m = groups[g]["metabolic_cost_j_per_kg_m"]
            print(f"  {g}: metabolic share {m['unassisted']:.3f} → {m['assisted']:.3f} ({m['delta_percent']:+.1f} %)")
    print(f"\nreflex parameters, {reoptimised_label} → adapted:")
    for v in adapted_run.spec.variables:
        old, new = reoptimised[v.key], adapted_values[v.name]
        print(f"  {v.key}: {old:.4g} → {new:.4g} ({100 * (new - old) / abs(old):+.1f} %)")
    # gait and muscles over the gait cycle (left leg, strides in the window)
    fig, axes = plt.subplots(2, 5, figsize=(17, 6.5), sharex=True)
    panels = [("angle", j) for j in (0, 1, 2)] + [("act", MUSCLE_NAMES.index(m)) for m in
                                                   ("left_SOL", "left_GAS", "left_TA", "left_VAS", "left_HAM",
                                                    "left_GLU", "left_HFL")]
    for name, r in results.items():
        data = from_simulation_result(r)
        hs = stance_edges_s(data.time_s, data.stance[:, 0])[0]
        win = (data.time_s[0] + window, data.time_s[-1])
        for ax, (kind, idx) in zip(axes.flat, panels, strict=True):
            signal = np.degrees(data.joint_angle_rad[:, idx]) if kind == "angle" else data.activation[:, idx]
            avg = normalise_to_cycle(data.time_s, signal, hs, window_s=win)
            ax.plot(avg.percent, avg.mean, label=name)
            ax.set_title(JOINT_NAMES[idx] + " (deg)" if kind == "angle" else MUSCLE_NAMES[idx] + " activation")
    for ax in axes[1]:
        ax.set_xlabel("% gait cycle (left heel strike)")
    axes.flat[0].legend(fontsize=7)
    fig.tight_layout()
    FIGURES.mkdir(parents=True, exist_ok=True)
    figure = FIGURES / f"adaptation_gait_cycle{'_reference' if args.reference else ''}{args.figure_suffix}.png"
    fig.savefig(figure, dpi=100)
    print(f"wrote {figure}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("speed-variant")
    p.add_argument("run")
    p.add_argument("--variant", help="name of the variant file to write (not with --list); without it "
                   "the chosen candidate goes to RUN/variant.json only (study (c)'s adapted gains)")
    p.add_argument("--max-candidates", type=int, default=40)
    p.add_argument("--list", type=int, default=0, metavar="N",
                   help="walk the N best candidates and print them; write no variant")
    p.add_argument("--no-reference", action="store_true",
                   help="do not check the chosen candidate with the reference integrator (RK4, 25 µs)")
    p.set_defaults(func=cmd_speed_variant)
    sub.add_parser("cot-speed").set_defaults(func=cmd_cot_speed)
    p = sub.add_parser("hilo-check")
    p.add_argument("run")
    integration = p.add_mutually_exclusive_group()
    integration.add_argument("--reference", action="store_true",
                             help="walk the unassisted baseline, the optimum and every sweep point with "
                             "the reference integrator (RK4, 25 µs)")
    integration.add_argument("--robust", action="store_true",
                   help="also walk every walk that is in the band with the reference and count it "
                   "only if it does not fall there (the rule of speed-variant)")
    p.set_defaults(func=cmd_hilo_check)
    p = sub.add_parser("adaptation")
    p.add_argument("profile_run")
    p.add_argument("adapted_run")
    p.add_argument("--duration", type=float, default=60.0)
    p.add_argument("--window-start", type=float, default=4.0)
    p.add_argument("--reference", action="store_true",
                   help="walk the four conditions with the reference integrator (RK4, 25 µs)")
    p.add_argument("--unassisted-run", metavar="RUN",
                   help="the re-optimised unassisted gains from this run of study (a) (its "
                   "speed-variant choice) instead of the shipped speed_1.35 variant")
    p.add_argument("--figure-suffix", default="", help="appended to the figure's file name")
    p.set_defaults(func=cmd_adaptation)
    args = parser.parse_args()
    args.func(args)


if __name__ == "__main__":
    main()
