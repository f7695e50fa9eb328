"""Accuracy of the default integrator with a device, against the converged reference.

For each shipped device, unpowered (actuators worn, zero command) and with a controller
(the hip exo with the AFO, the ankle devices with the time profile), a walk with the default
integrator (adaptive ROS2 W-method: tolerance 1e-3 and 250 µs tick, with an actuated ankle
50 µs and 3e-5) and with the converged
reference (RK4, 25 µs), and the figures of the accuracy contract (issue #10,
``bench_walk.py``): speed and stride time within 2 %, stance fraction within 0.01, the first
five gait events within 5 ms, over 30 s. Also printed: the steady stride (median of the last
10 s), the number of short "strides" (< 0.6 s: a heel bounce or a swing foot scuffing the
ground, see docs/devices.md), the first gait event (of the first 20) that differs by more
than 5 ms, the neural tick and tolerance ros2w used (with an actuated ankle the finer
``integration.actuated_ankle_*``, ``device.integration_with_device``) and the CPU times.

    .venv/bin/python benchmarks/device_accuracy.py [--duration 30] [--tolerance 1e-3 ...]
        [--cases ankle_emulator:none ...] [--set KEY=VALUE ...] [--json out/device_accuracy.json]
        [--ensemble 6 [--perturbation 1e-9] --neighbours [--references FILE.json]] [--jobs 2]

``--set`` applies to the walks compared with the reference (``--set integration.integrator=rk4
--set integration.dt_s=1.25e-5``: is the reference itself converged?), e.g. ``--set integration.actuated_ankle_dt_s=2.5e-4
--set integration.actuated_ankle_tolerance=1e-3`` for ros2w's plain settings with an ankle
device (the table before the actuated-ankle integration, docs/devices.md).

The walks with an ankle device are chaotic at the 1e-4 level (whether a swing foot scuffs or a
heel bounces), so one walk against one reference is ill-posed for them. ``--ensemble N`` adds
the well-posed contract (docs/devices.md, "Accuracy of the default integrator"): the
reference set is rk4 25 µs, rk4 12.5 µs (refinement) and N rk4 25 µs walks from seeded
perturbations of the initial state (normal, sd ``--perturbation`` in m/s or rad/s added to
the velocity of each of the 11 coordinates; the positions, and so the contacts at t = 0, stay
as they are: 1e-9 on a joint angle flips the left foot's contact at t = 0, whose points are on
the ground to the last bit, and delays its first touchdown by a row); each compared walk must have its speed and
stride within the set's range widened by 2 %, its stance fraction within the range widened by
0.01, fall only if a reference walk falls (and walk if one walks), and its first five gait
events within 5 ms of rk4 25 µs (trajectory-wise: they precede the divergence).
``--neighbours`` compares, instead of ``--tolerance``, ros2w at the tolerance it uses for the
case (with an actuated ankle 3e-5) and at 1/3, 2/3, 5/3 and 10/3 of it, so that one lucky
setting proves nothing. ``--jobs`` walks in that many processes (CPU times are per walk).
``--references FILE.json`` takes the reference sets from an earlier run's ``--json`` (they are
rk4 walks, the same whatever the compared settings): a second setting costs its own walks only.

A benchmark, not a test (``tests/test_device.py::test_default_integrator_tracks_rk4_with_a_device``
is the short check).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

import numpy as np
from assist_controllers.lib import as_assist_hook, get_controller_class
from geyer_sim.analysis.gait import summarise
from geyer_sim.model.device import SHIPPED, integration_with_device, load_device
from geyer_sim.model.parameters import REFERENCE_INTEGRATION as REFERENCE
from geyer_sim.model.parameters import load_parameters, parse_value
from geyer_sim.model.simulation import Simulation
from geyer_sim.model.state import IQD, NQ

REFINED = {"integration.integrator": "rk4", "integration.dt_s": 1.25e-5}
CONTROLLER_OF = {"hip_exo": "afo", "ankle_exo": "time_profile", "ankle_emulator": "time_profile"}
SHORT_STRIDE_S = 0.6
STEADY_LAST_S = 10.0
FIRST_EVENTS = 20  # the events of which the first one off by more than EVENTS_MS is printed
EVENTS_MS = 5.0  # the events are on the 1 ms rows: a difference is whole ms, rounded off its float noise
# --neighbours: the compared tolerances, as factors of the one ros2w uses for the case
NEIGHBOUR_FACTORS = (1 / 3, 2 / 3, 1.0, 5 / 3, 10 / 3)
# the figures of a walk and their allowances: relative (speed, strides, CoT) or absolute (stance fraction)
FIGURES = {"speed_mps": ("relative", 0.02), "stride_s": ("relative", 0.02), "steady_stride_s": ("relative", 0.02),
           "stance_left": ("absolute", 0.01), "stance_right": ("absolute", 0.01), "cot": ("relative", 0.02)}
CONTRACT_FIGURES = ("speed_mps", "stride_s", "stance_left", "stance_right")  # issue #10's; the rest shown


def walk(device_name: str, controller: str | None, overrides: dict, duration_s: float,
         velocity_noise: list[float] | None = None) -> dict:
    """``velocity_noise`` (NQ,): added to the initial velocities (the ensemble's perturbation)."""
    device = None if device_name == "none" else load_device(device_name)
    sim = Simulation(load_parameters(overrides=overrides), device=device)
    if velocity_noise is not None:
        sim.y[IQD : IQD + NQ] += velocity_noise
    hook = None if controller is None else as_assist_hook(get_controller_class(controller)({}))
    cpu0 = time.process_time()
    result = sim.run(duration_s, assist=hook, control_period_s=1e-3)
    cpu = time.process_time() - cpu0
    s = summarise(result)
    used = sim.params  # with an actuated ankle, ros2w's finer integration (integration_with_device)
    hs, to = result.events.heel_strike_s, result.events.toe_off_s
    left = np.asarray(hs[0])
    strides = np.diff(left)
    late = strides[left[1:] > duration_s - STEADY_LAST_S]
    events = sorted([(t, "HS L") for t in hs[0]] + [(t, "HS R") for t in hs[1]]
                    + [(t, "TO L") for t in to[0]] + [(t, "TO R") for t in to[1]])
    return {
        "fell": result.fell, "fall_time_s": s["fall_time_s"], "speed_mps": s["mean_speed_mps"],
        "stride_s": s["stride_time_s"], "stance": s["stance_fraction"],
        "cot": s["metabolic_cost_of_transport_j_per_kg_m"],
        "first_five_s": [hs[1][0], to[0][0], hs[0][0], to[1][0], hs[1][1]],
        "events": events, "steady_stride_s": float(np.median(late)) if len(late) else float("nan"),
        "short_strides": int(np.sum(strides < SHORT_STRIDE_S)), "cpu_s": cpu,
        "integrator": used.integrator, "dt_s": used.dt_s, "tolerance": used["integration.tolerance"],
    }


def ms(seconds: float) -> float:
    """``seconds`` in ms, to the ns (event times are row times: 5 ms is not 5.000000000000115)."""
    return round(seconds * 1e3, 6)


def first_event_off(ours: list, ref: list) -> tuple | None:
    """The first pair of gait events (ours, reference) of another kind or more than EVENTS_MS
    apart, (None, the reference's) where ours ends first; None if the sequences agree."""
    for i, ev_ref in enumerate(ref):
        if i >= len(ours):
            return None, ev_ref
        if ours[i][1] != ev_ref[1] or ms(abs(ours[i][0] - ev_ref[0])) > EVENTS_MS:
            return ours[i], ev_ref
    return None if len(ours) == len(ref) else (ours[len(ref)], None)


def parts_at_s(ours: dict, ref: dict) -> float | None:
    """When the gait events of two walks part (the earlier of the first differing pair), None if never."""
    off = first_event_off(ours["events"], ref["events"])
    return None if off is None else min(e[0] for e in off if e is not None)


def compare(ours: dict, ref: dict) -> dict:
    d_events = [ms(abs(a - b)) for a, b in zip(ours["first_five_s"], ref["first_five_s"], strict=True)]
    off = first_event_off(ours["events"][:FIRST_EVENTS], ref["events"][:FIRST_EVENTS])
    first_off = None
    if off is not None:
        (t_a, k_a), (t_b, k_b) = (e or (math.nan, "none") for e in off)
        first_off = f"{k_b} at {t_b:.3f} s (ours: {k_a} at {t_a:.3f} s)"
    out = {
        "speed_pct": (ours["speed_mps"] / ref["speed_mps"] - 1) * 100,
        "stride_pct": (ours["stride_s"] / ref["stride_s"] - 1) * 100,
        "stance": max(abs(ours["stance"][k] - ref["stance"][k]) for k in ("left", "right")),
        "first_five_ms": max(d_events),
        "steady_stride_pct": (ours["steady_stride_s"] / ref["steady_stride_s"] - 1) * 100,
        "first_event_off": first_off,
    }
    out["meets_contract"] = bool(abs(out["speed_pct"]) <= 2 and abs(out["stride_pct"]) <= 2
                                 and out["stance"] <= 0.01 and out["first_five_ms"] <= EVENTS_MS)
    return out


# ---- the well-posed contract over a reference ensemble (--ensemble) -----------------------------
def initial_velocity_noise(seed: int, size: float) -> list[float]:
    """The perturbation of an ensemble walk, seeded: normal noise of sd ``size`` (m/s, rad/s)
    on the initial velocity of each coordinate (Geyer's initial state, reference §5)."""
    return np.random.default_rng(seed).normal(0.0, size, NQ).tolist()


def figures(w: dict) -> dict:
    return {"speed_mps": w["speed_mps"], "stride_s": w["stride_s"], "steady_stride_s": w["steady_stride_s"],
            "stance_left": w["stance"]["left"], "stance_right": w["stance"]["right"], "cot": w["cot"]}


def spread(walks: list[dict]) -> dict:
    """Per figure over the reference set: min, max, mean, sd, and the band a compared walk must
    be in (the range widened by the figure's allowance); with the falls and the first five."""
    out = {}
    for key, (kind, allowance) in FIGURES.items():
        values = np.array([v for v in (figures(w)[key] for w in walks) if v is not None and math.isfinite(v)])
        if not len(values):
            out[key] = None
            continue
        lo, hi = float(values.min()), float(values.max())
        band = (lo * (1 - allowance), hi * (1 + allowance)) if kind == "relative" else (lo - allowance, hi + allowance)
        out[key] = {"min": lo, "max": hi, "mean": float(values.mean()), "sd": float(values.std(ddof=1)) if len(values) > 1 else 0.0,
                    "band": band}
    out["falls"] = [w["fall_time_s"] for w in walks if w["fell"]]
    out["walks"] = len(walks)
    return out


def ensemble_compare(ours: dict, ref: dict, band: dict) -> dict:
    """The well-posed contract for ``ours``: every contract figure inside the reference set's
    band, a fall only as a reference walk falls, the first five events within EVENTS_MS of ``ref``."""
    values = figures(ours)
    inside = {key: (None if band[key] is None or values[key] is None
                    else bool(band[key]["band"][0] <= values[key] <= band[key]["band"][1])) for key in FIGURES}
    fall_ok = (ours["fell"] and bool(band["falls"])) or (not ours["fell"] and len(band["falls"]) < band["walks"])
    first_five_ms = compare(ours, ref)["first_five_ms"]
    return {"inside": inside, "fall_as_a_reference_walk": fall_ok, "first_five_ms": first_five_ms,
            "parts_at_s": parts_at_s(ours, ref),
            "meets": bool(all(inside[k] for k in CONTRACT_FIGURES) and fall_ok and first_five_ms <= EVENTS_MS)}


def describe_spread(s: dict, members: list[dict], ref: dict) -> str:
    def fmt(key, scale=1.0, digits=4):
        f = s[key]
        return "n/a" if f is None else (f"{f['min'] * scale:.{digits}f}-{f['max'] * scale:.{digits}f} "
                                         f"({f['mean'] * scale:.{digits}f} ± {f['sd'] * scale:.{digits}f})")
    parts = [parts_at_s(m, ref) for m in members]
    first_five = max((compare(m, ref)["first_five_ms"] for m in members), default=0.0)
    return (f"speed {fmt('speed_mps')} m/s, stride {fmt('stride_s')} s, steady {fmt('steady_stride_s', digits=3)} s, "
            f"stance L {fmt('stance_left')} R {fmt('stance_right')}, CoT {fmt('cot', digits=3)}; falls "
            f"{len(s['falls'])} of {s['walks']} {[round(t, 2) for t in s['falls']]}; perturbed walks part from rk4 25 us at "
            f"{[None if t is None else round(t, 2) for t in parts]} s; their first five within {first_five:.2f} ms")


def label_of(w: dict) -> str:
    return f"{w['integrator']} {w['dt_s'] * 1e6:g} us" + (f" {w['tolerance']:g}" if w["integrator"] != "rk4" else "")


def compared_settings(device_name: str, extra: dict, tolerances: list[float], neighbours: bool) -> list[dict]:
    """The overrides of the walks compared with the reference for a case."""
    if not neighbours:
        return [{"integration.tolerance": tol, **extra} for tol in tolerances]
    device = None if device_name == "none" else load_device(device_name)
    used = integration_with_device(load_parameters(overrides=extra), device)["integration.tolerance"]
    return [{**extra, "integration.tolerance": t, "integration.actuated_ankle_tolerance": t}
            for t in (float(f"{used * f:.2g}") for f in NEIGHBOUR_FACTORS)]


def reference_sets(path: str, duration_s: float, ensemble: int, perturbation: float) -> dict:
    """(device, controller) → the reference set of an earlier ``--ensemble`` run's JSON, where
    it was made with the same duration, ensemble size and perturbation (events as tuples)."""
    with open(path) as f:
        data = json.load(f)
    out = {}
    for e in data.get("ensembles", []):
        if (len(e["walks"]) != ensemble + 2 or e["perturbation"] != perturbation
                or e.get("duration_s", duration_s) != duration_s):
            continue
        for w in e["walks"]:
            w["events"] = [tuple(ev) for ev in w["events"]]
        out[(e["device"], e["controller"] or "none")] = e["walks"]
    print(f"reference sets reused from {path}: {sorted(out)}", flush=True)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0)
    which = parser.add_mutually_exclusive_group()
    which.add_argument("--tolerance", type=float, nargs="+", default=[1e-3],
                       help="ros2w tolerances to compare (default: the default 1e-3)")
    which.add_argument("--neighbours", action="store_true",
                       help="compare ros2w at the tolerance it uses for the case and at 1/3, 2/3, 5/3, 10/3 of it")
    parser.add_argument("--cases", nargs="+", default=None,
                        help="DEVICE:CONTROLLER (controller 'none' = unpowered, device 'none' = the ideal "
                             "device, for comparison); default: every shipped device, unpowered and with a controller")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="parameter override for the ros2w walks")
    parser.add_argument("--ensemble", type=int, default=0, metavar="N",
                        help="the well-posed contract: N perturbed rk4 25 us walks and rk4 12.5 us in the reference set")
    parser.add_argument("--perturbation", type=float, default=1e-9,
                        help="sd of the ensemble's perturbation of the initial velocities (m/s, rad/s)")
    parser.add_argument("--references", default=None, metavar="FILE.json",
                        help="reuse the reference sets of an earlier --ensemble run's --json (rk4 walks: they do "
                             "not depend on --set, --tolerance or --neighbours; same --duration, --ensemble, "
                             "--perturbation)")
    parser.add_argument("--jobs", type=int, default=1, help="walks in that many processes")
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    extra = {k: parse_value(v) for k, _, v in (t.partition("=") for t in args.set)}
    cases = ([tuple(c.split(":")) for c in args.cases] if args.cases else
             [(d, c) for d in SHIPPED for c in ("none", CONTROLLER_OF[d])])
    reused = reference_sets(args.references, args.duration, args.ensemble, args.perturbation) if args.references else {}
    plans = []  # per case: (overrides, velocity noise) of its walks, the reference first
    for device_name, controller in cases:
        references = [(REFERENCE, None)]
        if args.ensemble:
            references += [(REFINED, None)] + [(REFERENCE, initial_velocity_noise(seed, args.perturbation))
                                               for seed in range(1, args.ensemble + 1)]
        if (device_name, controller) in reused:
            references = []  # taken from the file
        compared = [(o, None) for o in compared_settings(device_name, extra, args.tolerance, args.neighbours)]
        plans.append((references, compared))
    specs = [(d, None if c == "none" else c, o, args.duration, noise)
             for (d, c), (references, compared) in zip(cases, plans) for o, noise in references + compared]
    pool = ProcessPoolExecutor(args.jobs) if args.jobs > 1 else None
    done = iter(pool.map(walk, *zip(*specs)) if pool else (walk(*s) for s in specs))
    rows, ensembles = [], []
    for (device_name, controller), (references, compared) in zip(cases, plans):
        reference_set = reused.get((device_name, controller)) or [next(done) for _ in references]
        ref = reference_set[0]
        print(f"{device_name:<15} {controller:<13} rk4 25 us   : speed {ref['speed_mps']:.4f} m/s stride "
              f"{ref['stride_s']:.4f} s (steady {ref['steady_stride_s']:.3f}) stance {ref['stance']['left']:.4f} "
              f"short strides {ref['short_strides']} fell {ref['fell']} [{ref['cpu_s']:.0f} s CPU]", flush=True)
        band = None
        if args.ensemble:
            band = spread(reference_set)
            print(f"{'':<29} reference set of {band['walks']} (rk4 12.5 us, {args.ensemble} perturbed by "
                  f"{args.perturbation:g}): {describe_spread(band, reference_set[2:], ref)} "
                  f"[{sum(w['cpu_s'] for w in reference_set):.0f} s CPU]", flush=True)
            ensembles.append({"device": device_name, "controller": controller, "perturbation": args.perturbation,
                              "duration_s": args.duration, "spread": band, "walks": reference_set})
        for overrides, _ in compared:
            ours = next(done)
            c = compare(ours, ref)
            print(f"{'':<29} {label_of(ours):<19}: speed {c['speed_pct']:+.2f} % stride {c['stride_pct']:+.2f} % "
                  f"(steady {c['steady_stride_pct']:+.2f} %) stance {c['stance']:.4f} first five "
                  f"{c['first_five_ms']:.1f} ms short strides {ours['short_strides']} fell {ours['fell']} -> "
                  f"{'meets' if c['meets_contract'] else 'FAILS'} the contract; first event off by > 5 ms: "
                  f"{c['first_event_off']} [{ours['cpu_s']:.1f} s CPU, {ours['cpu_s'] / ref['cpu_s'] * 100:.0f} % of rk4's]",
                  flush=True)
            row = {"device": device_name, "controller": controller, "tolerance": ours["tolerance"],
                   "overrides": overrides, "reference": ref, "ros2w": ours, "comparison": c}
            if band is not None:
                e = row["ensemble_comparison"] = ensemble_compare(ours, ref, band)
                outside = [k for k in FIGURES if e["inside"][k] is False]
                print(f"{'':<49} reference set: {'meets' if e['meets'] else 'FAILS'} the well-posed contract "
                      f"(outside the band: {outside or 'none'}; fall as a reference walk {e['fall_as_a_reference_walk']}; "
                      f"parts from rk4 25 us at {e['parts_at_s']} s)", flush=True)
            rows.append(row)
        if band is not None:
            ours_all = [r["ros2w"] for r in rows[-len(compared):]]
            means = {k: np.nanmean([figures(w)[k] or math.nan for w in ours_all]) / band[k]["mean"] * 100 - 100
                     for k in ("speed_mps", "stride_s", "steady_stride_s", "cot") if band[k] is not None}
            print(f"{'':<29} mean of the {len(compared)} compared walks against the reference set's mean: "
                  + ", ".join(f"{k} {v:+.2f} %" for k, v in means.items()), flush=True)
    if pool:
        pool.shutdown()
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"rows": rows, "ensembles": ensembles}, f, indent=1, default=float)


if __name__ == "__main__":
    main()
