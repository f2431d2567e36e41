"""Anomalies: what the kernels detect in a step and repair or fail at. They are counted per
step attempt and recorded per accepted step (``/diagnostics/anomalies`` of the run file,
``result.diagnostics["anomalies"]``, the run summary and the progress display): never silent.

*Failures* (:data:`FAILURES`) are governed by ``run.on_anomaly``. With ``reject`` (the
default) a step attempt that has any is rejected and retried with half its dt; after
``run.max_rejections`` retries the run stops (exit 3), naming the first cell. With ``warn``
the step is accepted and they are counted.

* ``closure_unconverged``: mixed cells whose closure rule did not reach its tolerance within
  ``max_iterations`` (the cell keeps the last iterate, its volume and energy closed exactly);
* ``closure_failed``: mixed cells whose closure rule failed (the cell keeps its predictor
  phase states);
* ``failed_conversions``: inclusion particles whose phase transition (forward or back)
  found no admissible state of the new phase (they keep their phases).

*Repairs* (:data:`REPAIRS`) are counted and reported; they never reject a step:

* ``closure_fallback``: mixed cells with no admissible equilibrium, solved again with the
  constituents below ``Y_FALLBACK`` as traces (:mod:`shockmix.kernels.mixture`);
* ``held_out_constituents``: mixed cells whose equilibrium (after the fallback) left a
  constituent inadmissible (``c^2 <= 0``: e.g. copper pulled past the end of its tension
  branch by cold diamond stretched to -64 GPa beside it, ``tests/test_tension.py``), solved again with it held at its transported (or its
  accepted) state of positive pressure: it keeps its volume and energy and adds its own
  pressure to the cell's;
* ``restarted_constituents``: constituents below ``Y_SMALL`` whose transported state was
  inadmissible, restarted from the cell's mean state;
* ``volume_repaired``: mixed cells whose traces held more than the cell's volume (the active
  constituents were given the whole cell);
* ``dropped_increments``: inclusion phases whose FLIP increment would have made their volume
  non-positive (they kept their state).

*EOS counters* ``<counter>/<material>`` (e.g. ``clamped/water``): what a material's EOS counts
(:meth:`~shockmix.eos.EquationOfState.anomaly_counts`; CoolProp tables: evaluations clamped
into the table), in pure and mixed cells alike. They never reject a step.

All counts are of cells (or particles, or EOS evaluations) per step, summed over the passes
of an order-2 step.
"""

from __future__ import annotations

import numpy as np

FAILURES = ("closure_unconverged", "closure_failed", "failed_conversions")
REPAIRS = ("closure_fallback", "held_out_constituents", "restarted_constituents", "volume_repaired", "dropped_increments")


class AnomalyCounter:
    """The anomalies of one simulation: their names (:attr:`names`, the kinds the scene can
    have) and the counts of the latest step attempt (:meth:`attempt`)."""

    def __init__(self, sim):
        self.policy = sim.scene.run.on_anomaly
        names = []
        if sim.mixture is not None:
            names += ["closure_unconverged", "closure_failed", "closure_fallback", "held_out_constituents", "restarted_constituents", "volume_repaired"]
        if sim.inclusions is not None:
            names += ["dropped_increments"] + (["failed_conversions"] if sim.inclusions.diagrams else [])
        materials = [(sim.material, sim.eos)] if sim.mixture is None else list(zip(sim.mixture.names, sim.mixture.eos))
        #: (material, EOS) of the materials whose EOS counts anything
        self.counting = [(name, eos) for name, eos in materials if eos.anomaly_counts()]
        names += [f"{key}/{name}" for name, eos in self.counting for key in eos.anomaly_counts()]
        self.names = tuple(names)
        self.failures = [i for i, name in enumerate(self.names) if name in FAILURES]
        self._before = self._eos_counts()

    def _eos_counts(self) -> list[int]:
        return [n for _, eos in self.counting for n in eos.anomaly_counts().values()]

    def start(self) -> None:
        """The start of a step attempt."""
        self._before = self._eos_counts()

    def attempt(self, sim) -> np.ndarray:
        """The counts of the step attempt since :meth:`start`, in the order of :attr:`names`."""
        counts = []
        if sim.mixture is not None:
            st = sim.mixture.step_stats
            counts += [st.unconverged, st.failed, st.fallback, st.held_out, st.restarted, st.volume_repaired]
        if sim.inclusions is not None:
            counts += [sim.inclusions.dropped_increments] + ([sim.inclusions.failed_conversions] if sim.inclusions.diagrams else [])
        counts += [after - before for after, before in zip(self._eos_counts(), self._before)]
        return np.array(counts, dtype=np.int64)

    def failure_count(self, row: np.ndarray) -> int:
        """The failures (:data:`FAILURES`) among the counts ``row`` of an attempt."""
        return int(row[self.failures].sum())

    def describe_failures(self, row: np.ndarray) -> str:
        """``row``'s nonzero failures in words, e.g. ``closure unconverged 2, closure failed 1``."""
        return ", ".join(f"{self.names[i].replace('_', ' ')} {int(row[i])}" for i in self.failures if row[i])
