"""Study statistics, the results file (netCDF) and the figures.

Per grid point and doublet (n, m), over the samples whose analysis succeeded:

- the probability of instability at the operating point, ``k / N`` (``k``
  samples with a positive largest Floquet exponent out of ``N``), with a
  Wilson score or Clopper-Pearson (exact) confidence interval;
- quantiles, mean and standard deviation of the split (%) and of the largest
  Floquet exponent (1/s);
- the sensitivity ranking of the sampled tolerances: Spearman's rank
  correlation of each random input with the Floquet exponent, largest
  ``|rho|`` first.

The Wilson interval of level ``1 - alpha`` with ``z = Phi^{-1}(1 - alpha/2)``:

.. math::

    \\frac{\\hat p + z^2/(2N)}{1 + z^2/N} \\pm \\frac{z}{1 + z^2/N}
    \\sqrt{\\frac{\\hat p (1 - \\hat p)}{N} + \\frac{z^2}{4 N^2}}.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

QUANTILES = (0.05, 0.5, 0.95)

#: Float fields of a doublet verdict kept per sample (``unstable`` as 1/0, from the verdict).
VERDICT_FIELDS = ("f_low_hz", "f_high_hz", "split_percent", "orientation_deg", "split_estimate_percent",
                  "floquet_exponent", "damping_ratio", "unstable", "critical_friction", "analytic_floquet_exponent",
                  "analytic_critical_friction", "n_mode_floquet_exponent", "exponent_error", "frequency_error_hz",
                  "split_error_percent")
_UNITS = {"f_low_hz": "Hz", "f_high_hz": "Hz", "split_percent": "%", "orientation_deg": "deg", "split_estimate_percent": "%",
          "floquet_exponent": "1/s", "analytic_floquet_exponent": "1/s", "n_mode_floquet_exponent": "1/s", "damping_ratio": "1",
          "unstable": "1", "critical_friction": "1", "analytic_critical_friction": "1", "exponent_error": "1/s",
          "frequency_error_hz": "Hz", "split_error_percent": "%"}


def wilson_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion ``k / n`` (``(nan, nan)`` for ``n = 0``)."""
    from scipy.special import ndtri  # the normal quantile (scipy.stats, 1.5 s to import, is not needed)

    if n == 0:
        return math.nan, math.nan
    z = float(ndtri(0.5 + confidence / 2))
    p = k / n
    den = 1 + z * z / n
    c = (p + z * z / (2 * n)) / den
    h = z / den * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, c - h), min(1.0, c + h)


def clopper_pearson_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Exact (Clopper-Pearson) interval of a binomial proportion ``k / n``."""
    from scipy.stats import beta

    if n == 0:
        return math.nan, math.nan
    a = 1 - confidence
    lo = 0.0 if k == 0 else float(beta.ppf(a / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(beta.ppf(1 - a / 2, k + 1, n - k))
    return lo, hi


@dataclass(frozen=True)
class DoubletStatistics:
    """Statistics of one doublet at one grid point (see the module notes).

    ``split_quantiles`` / ``exponent_quantiles`` are at :data:`QUANTILES`;
    ``sensitivity`` is ``((variable, rho), ...)``, largest ``|rho|`` first.
    """

    grid_point: int
    n: int
    m: int
    valid: int
    unstable: int
    probability: float
    ci_low: float
    ci_high: float
    split_mean: float
    split_sd: float
    split_quantiles: tuple[float, ...]
    exponent_mean: float
    exponent_sd: float
    exponent_quantiles: tuple[float, ...]
    sensitivity: tuple[tuple[str, float], ...]
    split_values: tuple[float, ...] = ()
    exponent_values: tuple[float, ...] = ()


@dataclass(frozen=True)
class StudyReport:
    """All statistics of a study.

    Attributes
    ----------
    grid
        The grid points (swept values by parameter).
    doublets
        ``(n, m)`` of the doublets seen in any sample, sorted.
    statistics
        One :class:`DoubletStatistics` per grid point and doublet.
    failed
        Number of failed samples; ``errors`` the distinct messages with their counts.
    confidence, interval
        Of the confidence intervals.
    """

    name: str
    grid: tuple[dict[str, float], ...]
    doublets: tuple[tuple[int, int], ...]
    statistics: tuple[DoubletStatistics, ...]
    samples: int
    failed: int
    errors: tuple[tuple[str, int], ...]
    confidence: float
    interval: str
    variables: tuple[str, ...]

    def of(self, grid_point: int = 0) -> tuple[DoubletStatistics, ...]:
        """The statistics of one grid point, by doublet."""
        return tuple(s for s in self.statistics if s.grid_point == grid_point)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (without the per-sample values)."""
        rows = []
        for s in self.statistics:
            d = {k: getattr(s, k) for k in DoubletStatistics.__dataclass_fields__ if not k.endswith("_values")}
            d["sensitivity"] = [{"variable": v, "spearman_rho": r} for v, r in s.sensitivity]
            d["grid"] = self.grid[s.grid_point]
            rows.append(d)
        return {"study": self.name, "samples": self.samples, "failed": self.failed,
                "errors": [{"error": e, "count": c} for e, c in self.errors], "confidence": self.confidence,
                "interval": self.interval, "quantiles": list(QUANTILES), "grid": list(self.grid), "doublets": rows}


def _doublets(records: tuple[dict[str, Any], ...]) -> tuple[tuple[int, int], ...]:
    return tuple(sorted({(int(v["n"]), int(v["m"])) for r in records if r["ok"] for v in r["verdicts"]}))


def sample_arrays(records: tuple[dict[str, Any], ...], doublets: tuple[tuple[int, int], ...]) -> dict[str, np.ndarray]:
    """Per verdict field an array (sample, doublet), NaN where a sample failed or lacks the doublet (or the field)."""
    col = {d: j for j, d in enumerate(doublets)}
    out = {f: np.full((len(records), len(doublets)), np.nan) for f in VERDICT_FIELDS}
    for i, r in enumerate(records):
        for v in r["verdicts"]:
            j = col[(int(v["n"]), int(v["m"]))]
            for f in VERDICT_FIELDS:
                if f == "unstable":
                    x = float(v["verdict"] == "unstable") if "verdict" in v else None
                else:
                    x = v.get(f)  # fields newer than a journal are NaN
                out[f][i, j] = float(x) if x is not None else np.nan
    return out


def _ranks(x: np.ndarray) -> np.ndarray:
    """Ranks 1..n, ties given their average rank (as ``scipy.stats.rankdata``)."""
    _, inv, counts = np.unique(x, return_inverse=True, return_counts=True)
    return (np.cumsum(counts) - 0.5 * (counts - 1))[inv]


def _spearman(x: np.ndarray, y: np.ndarray) -> float:
    """Spearman's rank correlation: Pearson's of the (average-tie) ranks."""
    if x.size < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return math.nan
    rx, ry = _ranks(np.asarray(x, float)), _ranks(np.asarray(y, float))
    rx, ry = rx - rx.mean(), ry - ry.mean()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return float(np.clip((rx @ ry) / math.sqrt((rx @ rx) * (ry @ ry)), -1.0, 1.0))


def _quantiles(x: np.ndarray) -> tuple[float, ...]:
    return tuple(float(q) for q in np.quantile(x, QUANTILES)) if x.size else tuple(math.nan for _ in QUANTILES)


def input_matrix(study: Any, draws: Any) -> tuple[tuple[str, ...], np.ndarray]:
    """Names and values (sample, variable) of the drawn inputs of every sample (file units)."""
    from .sampling import variables

    names = tuple(v.name for v in variables(study))
    R = study.samples
    rows = [[draws[i % R][nm] for nm in names] for i in range(study.n_samples)]
    return names, np.array(rows, dtype=float).reshape(study.n_samples, len(names))


def summarize(study: Any, records: tuple[dict[str, Any], ...], draws: Any) -> StudyReport:
    """The :class:`StudyReport` of finished sample records (ordered by sample index)."""
    doublets = _doublets(records)
    arr = sample_arrays(records, doublets)
    names, X = input_matrix(study, draws)
    R = study.samples
    conf, kind = study.outputs.confidence, study.outputs.interval
    ci = wilson_interval if kind == "wilson" else clopper_pearson_interval
    stats = []
    for g in range(len(study.grid)):
        rows = slice(g * R, (g + 1) * R)
        for j, (n, m) in enumerate(doublets):
            e = arr["floquet_exponent"][rows, j]
            s = arr["split_percent"][rows, j]
            un = arr["unstable"][rows, j]
            ok = ~np.isnan(e)
            N, k = int(ok.sum()), int((un[ok] == 1).sum())
            lo, hi = ci(k, N, conf)
            sens = [(nm, _spearman(X[rows][ok, c], e[ok])) for c, nm in enumerate(names)]
            sens.sort(key=lambda t: -abs(t[1]) if not math.isnan(t[1]) else 1.0)
            stats.append(DoubletStatistics(
                grid_point=g, n=n, m=m, valid=N, unstable=k, probability=k / N if N else math.nan, ci_low=lo, ci_high=hi,
                split_mean=float(np.mean(s[ok])) if N else math.nan, split_sd=float(np.std(s[ok], ddof=1)) if N > 1 else math.nan,
                split_quantiles=_quantiles(s[ok]), exponent_mean=float(np.mean(e[ok])) if N else math.nan,
                exponent_sd=float(np.std(e[ok], ddof=1)) if N > 1 else math.nan, exponent_quantiles=_quantiles(e[ok]),
                sensitivity=tuple(sens), split_values=tuple(float(x) for x in s[ok]), exponent_values=tuple(float(x) for x in e[ok])))
    errs: dict[str, int] = {}
    for r in records:
        if not r["ok"]:
            errs[r["error"]] = errs.get(r["error"], 0) + 1
    return StudyReport(name=study.name, grid=study.grid, doublets=doublets, statistics=tuple(stats), samples=len(records),
                       failed=sum(errs.values()), errors=tuple(sorted(errs.items(), key=lambda t: -t[1])),
                       confidence=conf, interval=kind, variables=names)


def to_xarray(result: Any) -> Any:
    """All samples with their inputs, and the per-grid-point statistics, as an ``xarray.Dataset``."""
    import xarray as xr

    study, records, rep = result.study, result.records, result.report
    R = study.samples
    arr = sample_arrays(records, rep.doublets)
    names, X = input_matrix(study, result.draws)
    idx = np.arange(study.n_samples)
    ds = xr.Dataset(coords={"sample": idx, "doublet": np.arange(len(rep.doublets)), "input": list(names),
                            "grid_point": np.arange(len(study.grid))})
    ds["doublet_n"] = ("doublet", np.array([d[0] for d in rep.doublets], dtype="i4"))
    ds["doublet_m"] = ("doublet", np.array([d[1] for d in rep.doublets], dtype="i4"))
    for f in VERDICT_FIELDS:
        ds[f] = (("sample", "doublet"), arr[f], {"units": _UNITS[f]})
    ds["inputs"] = (("sample", "input"), X, {"long_name": "drawn tolerance values, file units (see input_unit)"})
    from .sampling import variables

    ds["input_unit"] = ("input", [v.unit for v in variables(study)])
    ds["grid_index"] = ("sample", (idx // R).astype("i4"))
    ds["replicate"] = ("sample", (idx % R).astype("i4"))
    ds["ok"] = ("sample", np.array([r["ok"] for r in records], dtype="i1"))
    ds["error"] = ("sample", np.array([r["error"] or "" for r in records], dtype=object))
    for sw in study.sweeps:
        vals = np.array([p[sw.parameter] for p in study.grid])
        ds[f"sweep_{sw.parameter}"] = ("grid_point", vals)
        ds[f"sample_{sw.parameter}"] = ("sample", vals[idx // R])
    for k in ("valid", "unstable", "probability", "ci_low", "ci_high", "split_mean", "split_sd", "exponent_mean", "exponent_sd"):
        a = np.array([[getattr(s, k) for s in rep.of(g)] for g in range(len(study.grid))], dtype=float)
        ds[f"stat_{k}"] = (("grid_point", "doublet"), a.reshape(len(study.grid), len(rep.doublets)))
    ds.attrs.update({"study": study.name, "source": study.source, "seed": study.seed, "samples_per_point": R,
                     "fingerprint": study.fingerprint(), "confidence": rep.confidence, "interval": rep.interval,
                     "sweeps": ",".join(s.parameter for s in study.sweeps), "disc": study.geometry.name})
    return ds


#: Draws the named figures of a report into a folder and returns their paths
#: (:func:`discsqueal.plotting.write_study_figures`; the study layer never imports plotting).
FigureWriter = Callable[[StudyReport, Path, tuple[str, ...]], dict[str, str]]


def write_outputs(result: Any, figures: FigureWriter | None = None) -> dict[str, str]:
    """Write ``samples.nc``, ``summary.json`` and (with a ``figures`` writer) the figures into ``result.out``."""
    from ..output import write_json, write_netcdf

    out: Path = result.out
    o = result.study.outputs
    files: dict[str, str] = {}
    if o.netcdf:
        files["netcdf"] = str(write_netcdf(out / "samples.nc", to_xarray(result)))
    if o.figures and figures is not None:
        files.update(figures(result.report, out, o.figures))
    if o.summary:
        summary = result.report.to_dict()
        summary.update({"fe_solves": result.fe_solves, "computed": result.computed, "resumed": result.resumed,
                        "files": dict(files)})
        files["summary"] = str(write_json(out / "summary.json", summary))
    return files
