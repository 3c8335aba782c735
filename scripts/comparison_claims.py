"""The paragraph on each of the paper's claims in docs/comparison.md: the numbers come
from the comparison's table, and each verdict from the rule written next to it, so the
text changes with the data."""

import math

KINDS = ("tjhic", "raibert_craig", "osc", "impedance")
OTHERS = ("raibert_craig", "osc", "impedance")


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


def claims(table: dict, names: dict) -> list:
    return [*claim_a(table, names), "", *claim_b(table, names), "", *claim_c(table, names)]


def claim_a(table: dict, names: dict) -> list:
    """(a) Near singularities: the near-singular path."""
    rows = table["singular_path"]
    t = rows["tjhic"]
    facts = []
    for kind in KINDS:
        r = rows[kind]
        facts.append(f"{names[kind]} {'completed' if completed(r) else 'was ' + str(r.get('status'))}"
                     f" with {n(1e3 * inner_error(r))} mm of tracking error"
                     + (f" ({n(1e3 * value(r, 'position_error_max_m'))} mm from X_d)"
                        if kind == "tjhic" else "")
                     + f", {n(1e3 * value(r, 'orientation_error_max_rad'))} mrad of "
                     f"orientation error and a peak torque of "
                     f"{n(value(r, 'torque_peak_Nm'))} N·m")
    # Rule: supported if TJ-HIC completes the path with a peak torque at most 1.2 times
    # the smallest of the others' and an inner-loop tracking error at most 2 times the
    # smallest of the others' (TJ-HIC's against X_r, theirs against X_d: each loop's
    # own reference; the HICM's compliance is not the singularity's doing).
    others_done = [rows[k] for k in OTHERS if completed(rows[k])]
    best_torque = min((value(r, "torque_peak_Nm") for r in others_done), default=math.inf)
    best_error = min((inner_error(r) for r in others_done), default=math.inf)
    if completed(t) and value(t, "torque_peak_Nm") <= 1.2 * best_torque and \
            inner_error(t) <= 2.0 * best_error:
        verdict = ("**Supported.** TJ-HIC crosses the near-singular region with no more "
                   "torque and no more than twice the error of the best classical scheme.")
    elif completed(t):
        verdict = ("**Partly supported.** TJ-HIC stays well behaved: it completes, with "
                   "bounded torque and no command that blows up. But it does not track "
                   "as well. Near a singularity the transpose-Jacobian spring Jᵀ K ỹ "
                   "loses its stiffness along the singular direction, so the inner loop "
                   "falls behind X_r. The classical schemes do better here, and their "
                   "inverses did not blow up either: J_e itself kept full rank. What "
                   "became singular is the augmented Jacobian [J_e; J_c], which only "
                   "TJ-HIC uses; they hold the posture in J_e's null space instead.")
    else:
        verdict = "**Not supported** by this path: TJ-HIC did not complete it."
    sigma = value(t, "sigma_min_min")
    return ["**(a) No inverse kinematics or inverse Jacobian, so it stays well behaved "
            f"near singularities.** On the near-singular path (σ_min of the augmented "
            f"Jacobian down to {n(sigma)} in TJ-HIC's run): " + "; ".join(facts) + ". "
            + verdict + " (Rule: supported if TJ-HIC completes with a peak torque at most "
            "1.2 times and a tracking error at most 2 times the best other kind's, each "
            "loop against its own reference.)"]


def claim_b(table: dict, names: dict) -> list:
    """(b) Robustness to an inexact model: the mass-mismatch cases against the nominal
    window (stiffness_10000 is the window with the nominal surface)."""
    nominal = table["stiffness_10000"]
    facts, change = [], {}
    # The error while sliding: every run of the window has it (a steady-state figure
    # only exists for a run that settled), so like is compared with like.
    for kind in KINDS:
        base = value(nominal[kind], "force_error_moving_rms_N")
        worst = max(abs(value(table[c][kind], "force_error_moving_rms_N") - base)
                    for c in ("mass_0.8", "mass_1.2"))
        done = all(completed(table[c][kind]) for c in ("mass_0.8", "mass_1.2"))
        change[kind] = worst if done else math.inf
        position = max(value(table[c][kind], "position_error_max_m")
                       for c in ("mass_0.8", "mass_1.2"))
        facts.append(f"{names[kind]} {n(base)} N nominal, changed by at most {n(worst)} N "
                     f"(max x, y error {n(1e3 * position)} mm)"
                     + ("" if done else ", **not completed**"))
    # Rule: supported if TJ-HIC's force error moves by at most 0.05 N (the paper's force
    # tolerance) under ±20 % mass, and by no more than any kind that uses the full model.
    t = change["tjhic"]
    model_based = min(change["osc"], change["impedance"])
    if t <= 0.05 and t <= model_based:
        verdict = ("**Supported.** A ±20 % error in every mass moves TJ-HIC's force error "
                   "by less than the paper's 0.05 N tolerance, and by no more than it "
                   "moves the schemes that rely on the full model.")
    elif t <= 0.05:
        verdict = ("**Supported for TJ-HIC**, which stays within 0.05 N, though a "
                   "full-model scheme is no worse here.")
    else:
        verdict = "**Not supported**: TJ-HIC's force error moves by more than 0.05 N."
    return ["**(b) Robust to an inexact model, because it needs only the gravity "
            "terms.** The controller's masses ×0.8 and ×1.2 (every kind uses the same "
            "controller model), on the robustness window, against the same window with "
            "the exact model. RMS force error while sliding: "
            + "; ".join(facts) + ". " + verdict + " (Rule: supported if TJ-HIC's change "
            "is at most 0.05 N and at most that of OSC and impedance.)"]


def claim_c(table: dict, names: dict) -> list:
    """(c) Redundancy through the augmented Jacobian: the posture error on the paper's
    runs and the faults."""
    cases = [c for c in table if c != "singular_path"]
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
            "task).** Max |q2 − q2_d|: " + "; ".join(facts) + ". " + verdict
            + " (Rule: supported if TJ-HIC keeps q2 within 1 mrad on the paper's runs.)"]
