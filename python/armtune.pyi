"""armtune: measured, reproducible gain tuning for PID and PID-SMC control of robot arms.

The engine of the ``armtune`` command line, numpy in and numpy out. Numbers
equal the command line's bit for bit; bad input raises :class:`InputError`.
"""
from typing import Any, Optional, Sequence

import numpy as np
import numpy.typing as npt

__version__: str

class InputError(ValueError):
    """Bad input: the message names the file, key or element, as the command line's does."""

class OutputError(OSError):
    """An output folder could not be written (or would overwrite files armtune did not write)."""

class Problem:
    """A problem file as loaded: the arm, the task, the reference gains and every setting."""

    @staticmethod
    def load(path: str) -> "Problem": ...
    @staticmethod
    def paper_set(n: int) -> "Problem": ...
    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def joints(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def sha256(self) -> str: ...
    def paper_gains(self, controller: str = "pid-smc") -> dict[str, Any]: ...
    def decision_names(self, controller: str = "pid-smc") -> list[str]: ...
    def simulate(self, gains: Optional[dict[str, Any]] = None, controller: str = "pid-smc") -> dict[str, Any]:
        """One run: t (n,), x, q, dq, tau, e, q_d (n, N) arrays; metrics (dict or None); completed; status; rhs_evals."""
    def decode(self, x: npt.ArrayLike, controller: str = "pid-smc") -> dict[str, Any]:
        """The gains of one decision vector, as simulate takes them."""
    def evaluate(self, x: npt.ArrayLike, controller: str = "pid-smc", threads: int = 0) -> dict[str, np.ndarray]:
        """Every metric, cost, feasible and completed for each row of the decision matrix x (rows, d)."""
    def tune(self, controller: str = "pid-smc", max_evals: int = -1, seed: int = -1, threads: int = -1,
             robust: bool = False, optimizer: str = "", out: str = "") -> dict[str, Any]:
        """What `armtune tune` reports (report.json as a dict); `out` writes the report folder too."""
    def compare(self, tuned: Sequence[str] = (), scenarios: Optional[Sequence[str]] = None, threads: int = 0,
                out: str = "") -> dict[str, Any]:
        """What `armtune compare --json` reports."""
    def pareto(self, controller: str = "pid-smc", objectives: Optional[Sequence[str]] = None, pop: int = 0,
               gens: int = 0, seed: int = -1, threads: int = 0, cross_check: bool = True,
               out: str = "") -> dict[str, Any]:
        """front.json as a dict, plus front_objectives: the front as an array (points, objectives)."""
    def identify(self, log: str, validate: str = "", threads: int = 0, out: str = "") -> dict[str, Any]:
        """What `armtune identify` reports (report.json as a dict); `out` writes the report folder too."""
    def excite(self, out: str = "") -> dict[str, Any]:
        """What `armtune excite` reports (excitation.json as a dict); `out` writes the folder too."""

def verify(path: str) -> list[str]:
    """Re-simulates a tuning report; the list of failures (empty: verified)."""
