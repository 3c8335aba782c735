"""The paragraph on each of the paper's claims in docs/comparison.md: the numbers come
from the comparison's table (table[rate][case][kind]), and each verdict from the rule
written next to it, so the text changes with the data."""

import math

KINDS = ("tjhic", "raibert_craig", "osc", "impedance")
OTHERS = ("raibert_craig", "osc", "impedance")
#: The rate the verdicts are given at (the paper's); the others are reported beside it.
REFERENCE = "1kHz"


def value(row: dict, key: str) -> float:
    v = row.get(key)
    return math.nan if v is None or (isinstance(v, float) and v != v) else float(v)


def completed(row: dict) -> bool:
    return row.get("status") == "completed"


def n(v: float, digits: int = 3) -> str:
    return "—" if v != v else f"{v:.{digits}g}"


def inner_error(row: dict) -> float:
    """The inner loop's error against its own reference: X_r − X for TJ-HIC (which has
    X_r), X_d − X for the others."""
    tracking = value(row, "tracking_error_max_m")
    return tracking if tracking == tracking else value(row, "position_error_max_m")


def claims(table: dict, names: dict, titles: dict) -> list:
    return [*claim_a(table, names, titles), "", *claim_b(table, names, titles), "",
            *claim_c(table[REFERENCE], names)]


def _path_facts(rows: dict, names: dict) -> str:
    facts = []
    for kind in KINDS:
        r = rows[kind]
        saturated = value(r, "torque_saturated_fraction")
        facts.append(f"{names[kind]} {'completed' if completed(r) else 'was ' + str(r.get('status'))}"
                     f" with {n(1e3 * inner_error(r))} mm of tracking error"
                     + (f" ({n(1e3 * value(r, 'position_error_max_m'))} mm from X_d)"
                        if kind == "tjhic" else "")
                     + f", a peak torque of {n(value(r, 'torque_peak_Nm'))} N·m"
                     + (f", saturated {n(100 * saturated, 2)} % of the time"
                        if saturated > 0 else ", never saturated"))
    return "; ".join(facts)


def claim_a(table: dict, names: dict, titles: dict) -> list:
    """(a) Near singularities: the path through a singularity of J_e (every kind's
    inverse is stressed), with the augmented-only path beside it."""
    rows = table[REFERENCE]["singular_path"]
    t = rows["tjhic"]
    # Rule: supported if TJ-HIC completes the J_e-singular path without saturating, with
    # a peak torque at most 1.2 times the smallest of the others' and an inner-loop
    # tracking error at most 2 times the smallest of the others' (TJ-HIC's against X_r,
    # theirs against X_d: each loop's own reference).
    others_done = [rows[k] for k in OTHERS if completed(rows[k])]
    best_torque = min((value(r, "torque_peak_Nm") for r in others_done), default=math.inf)
    best_error = min((inner_error(r) for r in others_done), default=math.inf)
    quiet = value(t, "torque_saturated_fraction") == 0
    if completed(t) and quiet and value(t, "torque_peak_Nm") <= 1.2 * best_torque and \
            inner_error(t) <= 2.0 * best_error:
        verdict = ("**Supported.** Through a singularity of J_e itself TJ-HIC stays "
                   "bounded, with no more torque and no more than twice the tracking "
                   "error of the best classical scheme.")
    elif completed(t) and quiet:
        verdict = ("**Partly supported.** TJ-HIC stays well behaved through the "
                   "singularity of J_e: it completes, never saturates, and no command "
                   "blows up (Jᵀ has no inverse to lose). But a classical scheme does "
                   "better on torque or tracking there: along the singular direction "
                   "the transpose-Jacobian spring loses its stiffness, and the inner loop "
                   "falls behind X_r.")
    elif completed(t):
        verdict = ("**Not supported** by this path: TJ-HIC completes it, but with its "
                   "torque saturated.")
    else:
        verdict = "**Not supported** by this path: TJ-HIC did not complete it."
    augmented = table[REFERENCE]["augmented_singular_path"]
    others_rates = []
    for rate, title in titles.items():
        if rate == REFERENCE or rate not in table:
            continue
        r = table[rate]["singular_path"]
        others_rates.append(f"at {title}: " + ", ".join(
            f"{names[k]} {'completed' if completed(r[k]) else r[k].get('status')}"
            f" (peak {n(value(r[k], 'torque_peak_Nm'))} N·m)" for k in KINDS))
    return ["**(a) No inverse kinematics or inverse Jacobian, so it stays well behaved "
            f"near singularities.** On the path through a singularity of J_e itself "
            f"(σ_min(J_e) down to {n(value(t, 'sigma_min_e_min'))} in TJ-HIC's run, at "
            f"{titles[REFERENCE]}): " + _path_facts(rows, names) + ". " + verdict
            + " On the path where only the augmented Jacobian nears a singularity "
            f"(σ_min {n(value(augmented['tjhic'], 'sigma_min_min'))}, J_e keeping full "
            f"rank): " + _path_facts(augmented, names) + ". "
            + ("Through J_e's singularity " + "; ".join(others_rates) + ". "
               if others_rates else "")
            + "(Rule: supported if TJ-HIC completes the J_e-singular path without "
            "saturating, with a peak torque at most 1.2 times and a tracking error at "
            "most 2 times the best other kind's, each loop against its own reference.)"]


def mass_change(rate_table: dict, kind: str) -> float:
    """The largest change of the RMS force error while sliding under the controller's
    masses ×0.8 and ×1.2, against the window with the exact model (stiffness_10000);
    inf if a run did not complete."""
    base = value(rate_table["stiffness_10000"][kind], "force_error_moving_rms_N")
    if not all(completed(rate_table[c].get(kind, {})) for c in ("mass_0.8", "mass_1.2")):
        return math.inf
    return max(abs(value(rate_table[c][kind], "force_error_moving_rms_N") - base)
               for c in ("mass_0.8", "mass_1.2"))


def claim_b(table: dict, names: dict, titles: dict) -> list:
    """(b) Robustness to an inexact model: the mass-mismatch cases against the nominal
    window, with the impedance with and without its integral force action."""
    reference = table[REFERENCE]
    kinds = KINDS + (("impedance_plain",) if "impedance_plain" in reference["mass_0.8"]
                     else ())
    change = {kind: mass_change(reference, kind) for kind in kinds}
    facts = [f"{names[kind]} {n(value(reference['stiffness_10000'][kind], 'force_error_moving_rms_N'))} N "
             f"nominal, changed by at most {n(change[kind])} N" for kind in kinds]
    # Rules. (1) TJ-HIC is robust if its change is at most 0.05 N (the paper's force
    # tolerance). (2) Integral force action explains it if the plain impedance (full
    # model, no force feedback) moves by more than 0.05 N and the same impedance with
    # the integral force action by at most 0.05 N. (3) Needing only g(q) is what
    # explains it only if TJ-HIC moves less than every full-model kind with an integral
    # (OSC, impedance), which move beyond the tolerance, by a margin (half).
    t = change["tjhic"]
    plain, integral = change.get("impedance_plain", math.nan), change["impedance"]
    integral_explains = plain > 0.05 >= integral
    model_based = min(change["osc"], integral)
    gravity_only_better = model_based > 0.05 and t <= 0.5 * model_based
    if t > 0.05:
        verdict = "**Not supported**: TJ-HIC's force error moves by more than 0.05 N."
    elif integral_explains and not gravity_only_better:
        verdict = ("**Restated: supported, but for another reason.** TJ-HIC holds its "
                   "force under a ±20 % mass error, and so does every kind with integral "
                   "force action: Raibert-Craig (g(q) only, like TJ-HIC), the OSC and the "
                   "impedance with the integral (both with the full, wrong model). The "
                   "plain impedance, the same full model without force feedback, is the "
                   "one that moves. So the robustness comes from integrating the force "
                   "error (TJ-HIC's HICM does, eq. 1), not from needing only g(q): an "
                   "error in the model is a force the integral takes out.")
    elif gravity_only_better:
        verdict = ("**Supported.** TJ-HIC's force error moves by less than half of what "
                   "it moves for the full-model kinds with the same integral force "
                   "action.")
    else:
        verdict = ("**Supported for TJ-HIC**, which stays within 0.05 N; what the other "
                   "kinds show does not single out either cause.")
    rates = []
    for rate, title in titles.items():
        if rate == REFERENCE or rate not in table:
            continue
        rates.append(f"at {title}: " + ", ".join(
            f"{names[k]} {n(mass_change(table[rate], k))} N" for k in kinds
            if k in table[rate]["mass_0.8"]))
    return ["**(b) Robust to an inexact model, because it needs only the gravity "
            "terms.** The controller's masses ×0.8 and ×1.2 (every kind uses the same "
            "controller model), on the robustness window, against the same window with "
            f"the exact model, at {titles[REFERENCE]}. RMS force error while sliding: "
            + "; ".join(facts) + ". " + verdict
            + (" The changes " + "; ".join(rates) + "." if rates else "")
            + " (Rules: TJ-HIC robust if its change is at most 0.05 N; the integral "
            "force action explains it if the plain impedance moves by more than 0.05 N "
            "and the impedance with the integral by at most 0.05 N; needing only g(q) "
            "explains it only if the full-model kinds with the integral move by more "
            "than 0.05 N and TJ-HIC by less than half of that.)"]


def claim_c(table: dict, names: dict) -> list:
    """(c) Redundancy through the augmented Jacobian: the posture error on the paper's
    runs and the faults (one rate's table)."""
    cases = [c for c in table if not c.endswith("singular_path")]
    facts, worst = [], {}
    for kind in KINDS:
        errors = [value(table[c][kind], "posture_error_max_rad") for c in cases
                  if completed(table[c][kind])]
        errors = [e for e in errors if e == e]
        worst[kind] = max(errors) if errors else math.nan
        paper = max(value(table[c][kind], "posture_error_max_rad") for c in (
            "simulation_surface_cleaning", "experiment_force_regulation",
            "experiment_surface_cleaning"))
        facts.append(f"{names[kind]} {n(1e3 * paper)} mrad on the paper's runs, "
                     f"{n(1e3 * worst[kind])} mrad at worst over every completed case")
    # Rule: supported if TJ-HIC holds q2 within the paper's 1 mrad on its three runs.
    paper_t = max(value(table[c]["tjhic"], "posture_error_max_rad") for c in (
        "simulation_surface_cleaning", "experiment_force_regulation",
        "experiment_surface_cleaning"))
    # Within 20 % counts as as tight (the figures differ in the last digit).
    tighter = [names[k] for k in OTHERS if worst[k] == worst[k] and
               worst[k] < 0.8 * worst["tjhic"]]
    alike = [names[k] for k in OTHERS if worst[k] == worst[k] and
             0.8 * worst["tjhic"] <= worst[k] <= 1.25 * worst["tjhic"]]
    verdict = ("**Supported**: the augmented Jacobian holds q2 within the paper's 1 mrad "
               "on its three runs" if paper_t <= 1e-3 else
               "**Not supported**: q2 leaves the paper's 1 mrad")
    if tighter:
        verdict += (". The null-space posture of " + ", ".join(tighter) + " holds it "
                    "tighter: the augmented Jacobian is one way to resolve redundancy, "
                    "not the only one that works")
    if alike:
        verdict += (". " + ", ".join(alike) + " (dynamically consistent null space) "
                    "holds it as tightly, within 20 %")
    verdict += "."
    return ["**(c) Redundancy resolved through the augmented Jacobian (the posture "
            "task).** Max |q2 − q2_d| at 1 kHz: " + "; ".join(facts) + ". " + verdict
            + " (Rule: supported if TJ-HIC keeps q2 within 1 mrad on the paper's runs.)"]
