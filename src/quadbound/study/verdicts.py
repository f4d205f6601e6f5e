"""Verdicts of the findings checks: one computed :class:`Check` of a claim, a
:class:`FindingResult` (a finding with its checks), the rules that combine them, and their
plain (JSON, xarray) forms. See :mod:`.findings` for the tolerance ``REL_TOL``."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

REL_TOL = 1e-6
DEFAULT_COUNT = 21
VERDICTS = ("agree", "partly", "disagree", "inconclusive")
COST = "cost_of_locomotion"
MDSR, GDSR = "mechanical_cost", "ground_cost"
NAMES = {COST: "cost", MDSR: "MDSR", GDSR: "GDSR"}

# --- results ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Check:
    """One computed test of a claim on a map: what was tested, the verdict, what the map shows
    and the numbers behind it. ``core``: part of the finding's statement (else an argument the
    text gives for it)."""

    claim: str
    verdict: str
    shows: str
    evidence: dict = field(default_factory=dict)
    core: bool = True

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict {self.verdict!r} is not one of {VERDICTS}")

    def to_dict(self) -> dict:
        return {
            "claim": self.claim,
            "verdict": self.verdict,
            "shows": self.shows,
            "evidence": _plain(self.evidence),
            "core": self.core,
        }


@dataclass(frozen=True)
class FindingResult:
    """A finding or guideline checked: the paper's claim, what the model shows, the verdict
    (one of ``VERDICTS``), the evidence, and the individual checks."""

    key: str  # "Finding 1", "Guideline 2", ...
    claim: str
    figures: tuple[int, ...]
    verdict: str
    model_shows: str  # what the core checks found
    evidence: dict  # the core checks' numbers and every check's verdict
    checks: tuple[Check, ...] = ()
    fixed: dict = field(default_factory=dict)  # figure name -> the values its sweep held fixed

    @property
    def supporting(self) -> str:
        """The text's own reasons for the claim, as checked (one line each)."""
        return "\n".join(
            f"{c.claim}: {c.verdict.upper()}: {c.shows}" for c in self.checks if not c.core
        )

    def to_dict(self) -> dict:
        return {
            "key": self.key,
            "claim": self.claim,
            "figures": list(self.figures),
            "verdict": self.verdict,
            "model_shows": self.model_shows,
            "evidence": _plain(self.evidence),
            "supporting": self.supporting,
            "checks": [c.to_dict() for c in self.checks],
            "fixed": _plain(self.fixed),
        }


def results_to_dataset(results):
    """The results as an ``xarray.Dataset`` along a ``finding`` dimension (strings; the evidence
    and the checks as JSON text)."""
    import xarray as xr

    rows = [r.to_dict() for r in results]
    keys = [r["key"] for r in rows]

    def column(name, dump=False):
        return ("finding", [json.dumps(r[name]) if dump else r[name] for r in rows])

    return xr.Dataset(
        {
            "claim": column("claim"),
            "figures": ("finding", [",".join(str(f) for f in r["figures"]) for r in rows]),
            "verdict": column("verdict"),
            "model_shows": column("model_shows"),
            "supporting": column("supporting"),
            "evidence": column("evidence", dump=True),
            "checks": column("checks", dump=True),
            "fixed": column("fixed", dump=True),
        },
        coords={"finding": keys},
        attrs={"rel_tol": REL_TOL, "verdicts": ", ".join(VERDICTS)},
    )


def _plain(value):
    """JSON-friendly: numpy scalars and arrays as Python floats and lists, NaN as None."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple | np.ndarray):
        return [_plain(v) for v in value]
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        v = float(value)
        return None if not math.isfinite(v) else round(v, 6)
    return value


def combine(checks) -> str:
    """A finding's verdict from its core checks: all agree -> agree, all disagree -> disagree,
    else partly; inconclusive checks count only when every check is inconclusive."""
    verdicts = [c.verdict for c in checks if c.core and c.verdict != "inconclusive"]
    if not verdicts:
        return "inconclusive"
    if all(v == "agree" for v in verdicts):
        return "agree"
    if all(v == "disagree" for v in verdicts):
        return "disagree"
    return "partly"


def fraction_verdict(hits: int, total: int) -> str:
    """agree when every row supports the claim, disagree when none does, partly in between."""
    if total == 0:
        return "inconclusive"
    if hits == total:
        return "agree"
    return "disagree" if hits == 0 else "partly"
