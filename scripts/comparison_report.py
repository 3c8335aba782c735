"""docs/comparison.md from the comparison's table (scripts/compare_controllers.py):
the tables, the figures, and a paragraph per claim of the paper whose numbers and
verdict come from the runs by the rules stated in it."""

from pathlib import Path

from tjhic_drake.atomic_files import write_atomically
from tjhic_drake.studies.summary import format_cell

TUNING = """\
## How each kind was tuned

The same rule tunes every kind from the same numbers, and by default those numbers
are TJ-HIC's own in the same scenario (`tjhic_drake/baselines/baseline_config.py`,
`resolve_targets`), which the gain rule derives for the control period
(`controller.gains: derived`; docs/rates.md). So every kind is tuned for the rate
alike, and a case with other TJ-HIC gains retunes every kind alike. Per axis of the
task frame:

| | position axes (S = 1) | force axes (S = 0) | additional task (q2) |
|---|---|---|---|
| TJ-HIC | inner loop: spring K_t = K_p σ / 2 and the task damping D of the gain rule, joint damping K_v; outer loop: Table 1's impedance | HICM: M_d, B_d (Table 1), force error integrated into X_r | augmented Jacobian, the same spring and damper |
| impedance | the same K_t and the same whole damping matrix D, the same K_v, tracking X_d itself | F_d fed forward, damper B_d (Table 1's), and the integral force action a user adds: F_d + 0.5 (F_d − F_e) + 2 ∫(F_d − F_e) in contact (the OSC's); "no force feedback" is the plain form | the same spring and damper in the dynamically consistent null space |
| OSC | K_p = K_t / Λ_ii and K_d = D_ii / Λ_ii at the start: TJ-HIC's bandwidth and damping ratio per axis, decoupled through Λ | F_d + 0.5 (F_d − F_e) + 2 ∫(F_d − F_e) in contact, damper B_d | as impedance |
| Raibert-Craig | resolved rate Ẋ_d + K_ik e through J⁺ (λ = 0.01), joint PD at ω_q = min(120 rad/s, the rule's fastest dampable mode), K_ik ≤ ω_q / 5 | admittance (F_d − F_e) / B_d with an integral (2 /s, in contact): the HICM's force bandwidth | J_cᵀ 10 (z_d − z) in the null space of J⁺ |

The same tuning effort went into each: none was tuned per case. The OSC's K_t,i / Λ_ii
stays below the rule's fastest dampable mode ω_max² (a Rayleigh quotient of the pencil
(K_t, Λ) the rule caps), and its K_d,i = D_ii / Λ_ii gives each decoupled axis the
Rayleigh damping ratio TJ-HIC's modes have. Raibert-Craig's joint servo is the one
loop the rule does not derive: its bandwidth is capped at ω_max (1 kHz: 120 rad/s is
below it; 250 Hz: 170 rad/s) with the rule's damping ratio there when capped.
"""


READING = """\
## Reading the numbers

* **TJ-HIC's position error is mostly designed compliance.** TJ-HIC's inner loop tracks
  X_r, not X_d. X_r is X_d passed through Table 1's impedance (M_d 477 kg, B_d
  1100 N·s/m, K_d 1100 N/m on the position axes). The friction on the sliding pad, about
  8 N, displaces it by 8 / 1100 = 7 mm, and a fast move lags behind it (ω = 1.5 rad/s).
  So its x, y error against X_d is 7.5 mm in the faults' slide, where the baselines,
  which track X_d stiffly, show 0.1-1 mm. The column "tracking error" is TJ-HIC's inner
  loop alone (X_r − X), the same job the baselines do against X_d. Which is better
  depends on the task: the paper wants a compliant reference; a user who wants X_d held
  stiffly should set K_position higher.
* **Force errors** are against the true contact force (the sensor's bias and noise are
  what the controllers see). A run that never settled within ±5 % has no steady-state
  figure; look at its error while sliding.
* **Peak torques** of 27-33 N·m are the arm's own gravity (REDIESTRO at its start).
  Larger values are a controller working hard.
"""


def status(row: dict) -> str:
    return "completed" if row.get("status") == "completed" else \
        f"**{row.get('status')}**: {row.get('reason', '')}"


def case_table(rows: dict, kinds, names) -> list:
    lines = ["| kind | status | force error, steady RMS (N) | force error sliding, RMS (N) "
             "| max x, y error (mm) | max tracking error, X_r − X (mm) | max posture error "
             "(mrad) | peak joint torque (N·m) | saturated fraction | min σ_min(J) | "
             "min σ_min(J_e) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for kind in kinds:
        r = rows[kind]
        lines.append(f"| {names[kind]} | {status(r)} | {format_cell(r.get('force_error_steady_rms_N'))} | "
                     f"{format_cell(r.get('force_error_moving_rms_N'))} | "
                     f"{format_cell(r.get('position_error_max_m'), 1e3)} | "
                     f"{format_cell(r.get('tracking_error_max_m'), 1e3)} | "
                     f"{format_cell(r.get('posture_error_max_rad'), 1e3)} | "
                     f"{format_cell(r.get('torque_peak_Nm'))} | "
                     f"{format_cell(r.get('torque_saturated_fraction'))} | "
                     f"{format_cell(r.get('sigma_min_min'))} | "
                     f"{format_cell(r.get('sigma_min_e_min'))} |")
    return lines


def fault_table(table: dict, faults: dict, kinds, names, metric: str, scale=1.0) -> list:
    lines = ["| family | case | " + " | ".join(names[k] for k in kinds) + " |",
             "|---|---|" + "---|" * len(kinds)]
    for family, cases in faults.items():
        for case in cases:
            cells = []
            for kind in kinds:
                r = table[case][kind]
                cells.append(format_cell(r.get(metric), scale) if r.get("status") == "completed"
                             else f"aborted ({format_cell(r.get(metric), scale)})")
            lines.append(f"| {family} | {case} | " + " | ".join(cells) + " |")
    return lines


def rate_section(table: dict, rate: str, title: str, paper_runs: dict, faults: dict,
                 kinds, names, duration: "float | None" = None) -> list:
    """The tables and figures of one control rate; ``duration``: s the paper's runs
    were shortened to (None: whole)."""
    lines = [f"## At {title}", "", "### The paper's runs", ""]
    if duration is not None:
        lines += [f"Each run's first {duration:g} s only (scripts/compare_controllers.py "
                  "runs them whole with --full_paper_runs).", ""]
    for case, run_title in paper_runs.items():
        lines += [f"#### {run_title}", "", *case_table(table[case], kinds, names), "",
                  f"![{run_title}, {title}](comparison/{rate}_{case}.png)", ""]
    plain = [k for k in table["mass_0.8"] if k not in kinds]
    lines += ["### The robustness faults", "",
              "The robustness campaign's window (docs/robustness.md): the pad 5 cm above "
              "the table, touch-down, F_d = −20 N, a 0.1 m slide along y at 4-8 s, "
              "10 s in all. Force error: steady-state RMS (N); a run that never settled "
              "has none.", "",
              *fault_table(table, faults, kinds, names, "force_error_steady_rms_N"), "",
              "Force error while sliding, RMS (N):", "",
              *fault_table(table, faults, kinds, names, "force_error_moving_rms_N"), "",
              "Max x, y position error (mm):", "",
              *fault_table(table, faults, kinds, names, "position_error_max_m", 1e3), "",
              "Peak joint torque (N·m):", "",
              *fault_table(table, faults, kinds, names, "torque_peak_Nm"), ""]
    if plain:
        lines += ["The Cartesian impedance without its force feedback, on the model "
                  "mismatch (RMS force error while sliding, N; steady RMS in brackets):",
                  "", "| case | " + " | ".join(names[k] for k in plain) + " |",
                  "|---|" + "---|" * len(plain)]
        for case in ("stiffness_10000", "mass_0.8", "mass_1.2"):
            cells = [f"{format_cell(table[case][k].get('force_error_moving_rms_N'))} "
                     f"({format_cell(table[case][k].get('force_error_steady_rms_N'))})"
                     for k in plain]
            lines.append(f"| {case} | " + " | ".join(cells) + " |")
        lines.append("")
    for family in faults:
        slug = family.replace(" ", "_")
        lines += [f"![{family}, {title}](comparison/{rate}_faults_{slug}.png)", ""]
    lines += ["### A path through a near-singular configuration of the augmented "
              "Jacobian", "",
              "Free space: from 0.24 m above the window's start, 0.24 m back towards the "
              "base in 4 s, and back in 4 s, x, y and the orientation position-controlled "
              "(z keeps its force selection with a token F_d of −0.1 N, 0.29 m above the "
              "table). On the way σ_min of the augmented Jacobian [J_e; J_c] falls to "
              "0.014 while J_e keeps full rank (scripts/compare_controllers.py).", "",
              *case_table(table["augmented_singular_path"], kinds, names), "",
              "### A path through a singularity of J_e itself", "",
              "Free space, 0.13-0.24 m above the table: the pose of a posture where "
              "σ_min(J_e) = 0 is crossed at 4 s, along the forward kinematics of a "
              "joint-space line through it (the pad travels 0.21 m in 8 s; x, z and the "
              "orientation position-controlled; scripts/compare_controllers.py). Every "
              "kind's J_e, Λ or J⁺ is singular there; "
              "the augmented Jacobian too.", "",
              *case_table(table["singular_path"], kinds, names), "",
              f"![Through a singularity of J_e, {title}](comparison/{rate}_singular_path.png)",
              ""]
    return lines


def write_report(doc: Path, table: dict, paper_runs: dict, faults: dict, kinds, names,
                 figures, titles: dict, durations: "dict | None" = None) -> None:
    """``durations``: rate → s the paper's runs were shortened to (None: whole)."""
    durations = durations or {}
    from comparison_claims import claims

    lines = ["# TJ-HIC against the classical schemes", "",
             "Generated by `python3 scripts/compare_controllers.py`, which runs every kind "
             "(`controller.kind`: `tjhic`, `raibert_craig`, `osc`, `impedance`; "
             "tjhic_drake/baselines) through the study runner on the paper's three runs, "
             "the robustness faults and two paths through singular configurations, on "
             "REDIESTRO, in the same station, at 1 kHz, 500 Hz and 250 Hz (no transport "
             "delay; docs/rates.md has the delay). Force errors use the true contact "
             "force; definitions in `tjhic_drake/run/metrics.py`. Every kind's gains are "
             "derived for the rate, so the paper's experiments run with TJ-HIC's "
             "experimental gains at 1 kHz only, and with derived gains at 500 and "
             "250 Hz.",
             "", TUNING, READING]
    for rate, title in titles.items():
        if rate in table:
            lines += rate_section(table[rate], rate, title, paper_runs, faults, kinds,
                                  names, durations.get(rate))
    lines += ["## The paper's claims, against the data", "",
              *claims(table, names, titles), ""]
    text = "\n".join(lines)
    write_atomically(doc, lambda f: f.write_text(text))
