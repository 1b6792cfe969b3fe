"""The deprecated names that still work, and the one warning each gives.

`objective` on a run (`Run`, `sim.SimRun`, `sweeps.RunRecord`, `runfile.SavedRun`) was the
tip position error while `StepResult.objective` is the task's value; the run's name is now
`position_error`, beside `task_value` (see docs/names.md)."""

from __future__ import annotations

import warnings

import numpy as np


def run_objective(run) -> np.ndarray:
    """`run.position_error`, with the `DeprecationWarning` of the old name `objective`."""
    warnings.warn(
        f"{type(run).__name__}.objective is deprecated: it is the tip position error, use "
        f"{type(run).__name__}.position_error ({type(run).__name__}.task_value, where the run "
        "has it, is the value of the task's objective)",
        DeprecationWarning,
        stacklevel=3,
    )
    return run.position_error
