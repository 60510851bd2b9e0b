"""The identification loop on a PUMA 560 that is not its CAD model, end to end.

    python3 examples/identification/puma560.py [--armtune build/armtune] [--out results/identification-puma560]

The "real" arm is problems/puma560-drives.toml with every moving link's mass and
inertia x (1.10, 1.15, ..., 1.35) from the first link out and the drives'
armature x 1.2, damping x 0.8, Coulomb friction x 1.3. It is written out as a
URDF and a problem file (real/), and it is the only place the truth appears:
armtune sees it through logs alone.

1. `armtune excite` twice (seeds 1 and 2): two exciting trajectories.
2. The real arm tracks each under the problem's PID gains (`armtune simulate`,
   sampled at 1 kHz, torque limits on); its log is the simulated q rounded to an
   encoder step of 2.4e-5 rad and the applied torque plus white noise of
   sigma_tau = 0.5 N m (numpy, seeded): run1.csv, run2.csv. run2.csv also
   states the run that made it (the commanded q, the controller and its gains),
   as a robot's log can, for the closed-loop replay.
3. `armtune identify` on run1.csv, validated on run2.csv, and the replay of
   run2's run on the identified arm and on the CAD model.
4. `armtune tune` (PID) on the identified arm, nominally and robustly over
   its fit's uncertainty, and on the CAD model; every set of gains then runs on
   the real arm's step task (`armtune simulate`). summary.md tabulates it.

Every number in summary.md is computed by this script from armtune's outputs.
"""
import argparse
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tomllib
import xml.etree.ElementTree as ET

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
SIGMA_TAU = 0.5      # N m, the torque sensor's noise
ENCODER = 2.4e-5     # rad, the encoder's step
LINK_SCALE = [1.10 + 0.05 * k for k in range(6)]
DRIVE_SCALE = {"armature": 1.2, "damping": 0.8, "friction": 1.3}


def run(armtune, args, cwd):
    print("$ armtune " + " ".join(args), flush=True)
    r = subprocess.run([str(armtune)] + args, cwd=cwd, text=True, capture_output=True)
    if r.returncode != 0:
        sys.exit(f"armtune {' '.join(args)} failed ({r.returncode}):\n{r.stderr}")
    return r.stdout


def real_urdf(cad_urdf, out):
    """The CAD URDF with each moving link's <mass> and <inertia> scaled."""
    tree = ET.parse(cad_urdf)
    robot = tree.getroot()
    movers = [j.find("child").get("link") for j in robot.findall("joint") if j.get("type") in ("revolute", "continuous")]
    links = {l.get("name"): l for l in robot.findall("link")}
    for k, name in enumerate(movers):
        inertial = links[name].find("inertial")
        if inertial is None:
            continue
        m = inertial.find("mass")
        m.set("value", repr(float(m.get("value")) * LINK_SCALE[k]))
        inertia = inertial.find("inertia")
        for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
            inertia.set(key, repr(float(inertia.get(key)) * LINK_SCALE[k]))
    tree.write(out, xml_declaration=True, encoding="unicode")


def scaled_array(text, key, factor):
    m = re.search(rf"^{key} = \[([^\]]*)\]", text, re.M)
    values = [float(v) * factor for v in m.group(1).split(",")]
    return text[: m.start()] + f"{key} = [{', '.join(repr(v) for v in values)}]" + text[m.end():]


def real_problem(cad_text, urdf, name, reference=None):
    """puma560-drives.toml on the real arm; with `reference`, tracking that trajectory."""
    t = cad_text.replace('urdf = "arms/puma560.urdf"', f'urdf = "{urdf}"')
    t = re.sub(r'^name = ".*"', f'name = "{name}"', t, count=1, flags=re.M)
    for key, f in DRIVE_SCALE.items():
        t = scaled_array(t, key, f)
    if reference:
        t = re.sub(r"^q0 = .*\n", "", t, flags=re.M)
        t = re.sub(r"^qf = .*\n", "", t, flags=re.M)
        t = t.replace("[task]\n", f'[task]\nreference = "csv"\nfile = "{reference}"\n', 1)
        # The trajectory starts at rest at its first row: so does the arm.
        first = np.loadtxt(REAL_DIR / reference, delimiter=",", skiprows=1, max_rows=1)
        n = (len(first) - 1) // 3
        t = t.replace("[task]\n", f"[task]\nq0 = [{', '.join(repr(v) for v in first[1:1 + n])}]\n", 1)
    return t


def log_from_run(trajectory_csv, out, seed, gains=None):
    """The robot's log: q on the encoder's grid, the torque with sensor noise;
    with `gains` (PID), also the run it states: the commanded q and the gains."""
    with open(trajectory_csv) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(trajectory_csv, delimiter=",", skiprows=1)
    n = sum(1 for h in header if re.fullmatch(r"q\d+", h))
    t = data[:, header.index("t")]
    q = data[:, [header.index(f"q{j + 1}") for j in range(n)]]
    tau = data[:, [header.index(f"tau{j + 1}") for j in range(n)]]
    rng = np.random.default_rng(seed)
    q = ENCODER * np.round(q / ENCODER)
    tau = tau + rng.normal(0.0, SIGMA_TAU, tau.shape)
    cols = ["t"] + [f"q{j + 1}" for j in range(n)] + [f"tau{j + 1}" for j in range(n)]
    fmt = ["%.6f"] + ["%.10g"] * n + ["%.7g"] * n
    columns, head = [t, q, tau], ",".join(cols)
    if gains is not None:
        columns.append(data[:, [header.index(f"qd{j + 1}") for j in range(n)]])
        fmt += ["%.10g"] * n
        head = (f"# replay controller = pid\n# replay gains = {json.dumps(gains)}\n" + head
                + "".join(f",qref{j + 1}" for j in range(n)))
    np.savetxt(out, np.column_stack(columns), delimiter=",", header=head, comments="", fmt=fmt)


def metrics(armtune, problem, gains, cwd, out):
    args = ["simulate", "--problem", problem, "--controller", "pid", "--json", "--no-figures", "--out", out]
    if gains:
        args += ["--gains", gains]
    return json.loads(run(armtune, args, cwd))["metrics"]


REAL_DIR = None  # out/real, set by main


def main():
    global REAL_DIR
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--armtune", default=str(ROOT / "build" / "armtune"))
    ap.add_argument("--out", default=str(ROOT / "results" / "identification-puma560"))
    a = ap.parse_args()
    armtune = pathlib.Path(a.armtune).resolve()
    out = pathlib.Path(a.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    REAL_DIR = out / "real"
    REAL_DIR.mkdir(exist_ok=True)
    cad = ROOT / "problems" / "puma560-drives.toml"
    cad_text = cad.read_text()

    # Every command runs from the repository's top, on paths relative to it,
    # so the reports name no machine's folders.
    o = os.path.relpath(out, ROOT)

    # 1. Two exciting trajectories (the second from its own seed).
    seed2 = out / "puma560-drives-seed2.toml"
    seed2.write_text(cad_text.replace('urdf = "arms/puma560.urdf"', 'urdf = "../../problems/arms/puma560.urdf"')
                     + "\n[excitation]\nseed = 2\n")
    run(armtune, ["excite", "--problem", "problems/puma560-drives.toml", "--out", f"{o}/excite1"], ROOT)
    run(armtune, ["excite", "--problem", f"{o}/puma560-drives-seed2.toml", "--out", f"{o}/excite2"], ROOT)

    # 2. The real arm runs them; its logs.
    real_urdf(ROOT / "problems" / "arms" / "puma560.urdf", REAL_DIR / "puma560-real.urdf")
    (REAL_DIR / "real.toml").write_text(real_problem(cad_text, "puma560-real.urdf", "PUMA 560, the real arm"))
    for k in (1, 2):
        ref = f"../excite{k}/trajectory.csv"
        (REAL_DIR / f"run{k}.toml").write_text(
            real_problem(cad_text, "puma560-real.urdf", f"PUMA 560, the real arm, excitation {k}", ref))
        run(armtune, ["simulate", "--problem", f"{o}/real/run{k}.toml", "--controller", "pid", "--no-figures",
                      "--out", f"{o}/real/run{k}"], ROOT)
        stated = None
        if k == 2:  # the validation log states its run (the fitted one could too; it is left as logs mostly are)
            stated = {key: tomllib.loads((REAL_DIR / "run2.toml").read_text())["gains"]["pid"][key]
                      for key in ("kp", "kd", "ki")}
        log_from_run(REAL_DIR / f"run{k}" / "trajectory-pid.csv", out / f"run{k}.csv", seed=k, gains=stated)

    # 3. Identify.
    run(armtune, ["identify", "--problem", "problems/puma560-drives.toml", "--log", f"{o}/run1.csv", "--validate",
                  f"{o}/run2.csv", "--out", f"{o}/identify"], ROOT)
    report = json.loads((out / "identify" / "report.json").read_text())

    # 4. Tune on each model; run every set of gains on the real arm.
    ident = f"{o}/identify/identified.toml"
    run(armtune, ["tune", "--problem", ident, "--controller", "pid", "--no-figures", "--out", f"{o}/tune-identified"], ROOT)
    run(armtune, ["tune", "--problem", ident, "--controller", "pid", "--robust", "--no-figures", "--out", f"{o}/tune-identified-robust"], ROOT)
    run(armtune, ["tune", "--problem", "problems/puma560-drives.toml", "--controller", "pid", "--no-figures", "--out", f"{o}/tune-cad"], ROOT)
    run(armtune, ["tune", "--problem", f"{o}/real/real.toml", "--controller", "pid", "--no-figures", "--out", f"{o}/tune-real"], ROOT)
    rows = [("the problem's reference gains", None)] + [
        (label, f"{o}/{d}/report.json") for label, d in (("tuned on the CAD model", "tune-cad"),
                                                         ("tuned on the identified arm", "tune-identified"),
                                                         ("tuned robustly on the identified arm", "tune-identified-robust"),
                                                         ("tuned on the real arm (for reference)", "tune-real"))]
    table = []
    for label, gains in rows:
        on_real = metrics(armtune, f"{o}/real/real.toml", gains, ROOT, f"{o}/real/sim")
        on_ident = metrics(armtune, ident, gains, ROOT, f"{o}/identify/sim")
        table.append((label, on_real, on_ident))

    joints = list(report["noise_std"].keys())
    md = ["# The identification loop on a PUMA 560 (examples/identification/puma560.py)", "",
          f"Real arm: links x {', '.join(f'{s:.2f}' for s in LINK_SCALE)}, armature x 1.2, damping x 0.8, "
          f"friction x 1.3 against problems/puma560-drives.toml. Logs: 10 s at 1 kHz, sigma_tau = {SIGMA_TAU} N m, "
          f"encoder {ENCODER} rad.", "",
          f"{len(report['base_parameters'])} base parameters; poorly excited: {', '.join(report['poorly_excited']) or 'none'}.", "",
          "| joint | noise std | validation RMS, identified | validation RMS, CAD model |", "|---|---|---|---|"]
    for j in joints:
        md.append(f"| {j} | {report['noise_std'][j]:.4g} | {report['validation_rms']['fit'][j]:.4g} | "
                  f"{report['validation_rms']['problem_model'][j]:.4g} |")
    rp = report["replay"]
    md += ["", f"Closed-loop replay of run2's run ({rp['controller']}, {rp['duration_s']:g} s, {rp['samples']} samples): "
           "q error against the log [mrad].", "",
           "| joint | RMS, identified arm | max, identified arm | RMS, CAD model | max, CAD model |", "|---|---|---|---|---|"]
    for j in joints:
        md.append(f"| {j} | {1e3 * rp['q_rms']['identified'][j]:.3g} | {1e3 * rp['q_max']['identified'][j]:.3g} | "
                  f"{1e3 * rp['q_rms']['problem_model'][j]:.3g} | {1e3 * rp['q_max']['problem_model'][j]:.3g} |")
    md += ["", "| gains | ISE on the real arm | ISE on the identified arm | peak torque on the real arm [N m] | settles on the real arm |",
           "|---|---|---|---|---|"]
    for label, r, i in table:
        md.append(f"| {label} | {r['ise']:.5g} | {i['ise']:.5g} | {r['peak_torque']:.4g} | "
                  f"{'yes' if r['settling_time'] is not None else 'no'} |")
    (out / "summary.md").write_text("\n".join(md) + "\n")
    # The runs behind the logs and the tables can be made again; the logs are kept (verify reads them).
    for d in ("real/run1", "real/run2", "real/sim", "identify/sim"):
        shutil.rmtree(out / d, ignore_errors=True)
    print("\n".join(md))


if __name__ == "__main__":
    main()
