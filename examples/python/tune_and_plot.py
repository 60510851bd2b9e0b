"""Tune the paper's set 2, then plot the reference against the tuned response and a Pareto front.

    PYTHONPATH=build/python python3 examples/python/tune_and_plot.py [OUTPUT_FOLDER]

Writes response.png and front.png into OUTPUT_FOLDER (default: the working folder).
"""
import os
import sys

import matplotlib

if not os.environ.get("DISPLAY"):
    matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import armtune  # noqa: E402


def main(out="."):
    p = armtune.Problem.paper_set(2)
    report = p.tune(controller="pid-smc", max_evals=150, threads=2)
    paper = p.simulate(controller="pid-smc")
    tuned = p.simulate(gains=report["gains"]["tuned"], controller="pid-smc")
    print(f"ISE: paper {paper['metrics']['ise']:.4f}, tuned {tuned['metrics']['ise']:.4f}")

    fig, axes = plt.subplots(2, p.joints, figsize=(10, 6), sharex=True)
    for j in range(p.joints):
        for run, label in ((paper, "paper gains"), (tuned, "tuned")):
            axes[0, j].plot(run["t"], run["e"][:, j], label=label)
            axes[1, j].plot(run["t"], run["tau"][:, j], label=label)
        axes[0, j].set_title(p.joint_names[j])
        axes[1, j].set_xlabel("t [s]")
    axes[0, 0].set_ylabel("error [rad]")
    axes[1, 0].set_ylabel("torque [N m]")
    axes[0, 0].legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "response.png"), dpi=100)

    front = p.pareto(pop=16, gens=5, cross_check=False, threads=2)
    f = front["front_objectives"]
    fig2, ax = plt.subplots(figsize=(6, 4))
    ax.plot(f[:, 0], f[:, 1], "o", ms=3, label="front")
    ax.plot(front["paper"]["ise"], front["paper"]["peak_torque"], "r*", ms=12, label="paper gains")
    ax.set_xlabel("ise [rad^2 s]")
    ax.set_ylabel("peak torque [N m]")
    ax.legend()
    fig2.tight_layout()
    fig2.savefig(os.path.join(out, "front.png"), dpi=100)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
