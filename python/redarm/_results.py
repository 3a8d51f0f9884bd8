"""The results of redarm's analyses: each wraps the command line's report (the same JSON
document as ``--json``, value for value), the arrays that go with it, and its plots.

Every result has ``report`` (the document as a dict), ``to_json()``, attribute access
to the report's top-level keys (``result.components``), ``plots()`` (SVG texts) and an
HTML view for notebooks (``_repr_html_``).
"""

from __future__ import annotations

import html
import json
import os
from typing import Any, Dict, Iterator, List, NamedTuple, Optional, Tuple

import numpy as np


class Result:
    """A report of one analysis: ``report`` (dict), its arrays, its plots."""

    def __init__(self, native: Any) -> None:
        self._native = native
        self._report: Optional[Dict[str, Any]] = None

    @property
    def kind(self) -> str:
        """The command that made it: ``ik``, ``selfmotion``, ``eval``, ``track``, ..."""
        return self._native.kind

    @property
    def report(self) -> Dict[str, Any]:
        """The report as the command line's ``--json`` prints it, as a dict."""
        if self._report is None:
            self._report = json.loads(self._native.json)
        return self._report

    def to_json(self, indent: Optional[int] = None) -> str:
        """The report as JSON text (keys sorted, as the command line prints it)."""
        if indent is None:
            return self._native.json
        return json.dumps(self.report, indent=indent, sort_keys=True)

    def plots(self) -> List[Tuple[str, str]]:
        """The plots as ``(file name, SVG text)`` pairs, drawn now."""
        return self._native.plots()

    def save_plots(self, directory: "str | os.PathLike[str]") -> List[str]:
        """Write the plots into ``directory`` (made if missing); returns the paths."""
        os.makedirs(directory, exist_ok=True)
        paths = []
        for name, svg in self.plots():
            path = os.path.join(directory, name)
            tmp = path + ".tmp"
            with open(tmp, "w", encoding="utf-8") as f:
                f.write(svg)
            os.replace(tmp, path)
            paths.append(path)
        return paths

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        arrays = self._native.arrays
        if name in arrays:
            return arrays[name]
        report = self.report
        if name in report:
            return report[name]
        raise AttributeError(f"{type(self).__name__} has no attribute {name!r}; the report has {sorted(report)}")

    def __dir__(self) -> List[str]:
        return sorted(set(super().__dir__()) | set(self.report) | set(self._native.arrays))

    def _summary_rows(self) -> List[Tuple[str, str]]:
        return [(k, _short(v)) for k, v in sorted(self.report.items()) if not isinstance(v, (dict, list))]

    def _repr_html_(self) -> str:
        rows = "".join(
            f"<tr><th style='text-align:left'>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>"
            for k, v in self._summary_rows()
        )
        figures = "".join(f"<figure title='{html.escape(n)}'>{svg}</figure>" for n, svg in self.plots())
        title = html.escape(f"{type(self).__name__} ({self.kind})")
        return f"<div><strong>{title}</strong><table>{rows}</table>{figures}</div>"

    def __repr__(self) -> str:
        fields = ", ".join(f"{k}={v}" for k, v in self._summary_rows()[:6])
        return f"{type(self).__name__}({fields})"


def _short(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


class IkResult(Result):
    """Every inverse-kinematics solution found: ``solutions`` is an ``(m, dof)`` array
    (one row per posture, or per self-motion component for a redundant goal); the
    report's figures (``search``, ``components``, per-solution errors) are attributes."""

    @property
    def solutions(self) -> np.ndarray:
        """The solutions, ``(m, dof)``, rad (m for prismatic joints)."""
        return self._native.arrays["solutions"]

    def __len__(self) -> int:
        return len(self.solutions)

    def __iter__(self) -> Iterator[np.ndarray]:
        return iter(self.solutions)

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        return np.asarray(self.solutions, dtype=dtype)

    def _summary_rows(self) -> List[Tuple[str, str]]:
        s = self.report["search"]
        return [
            ("solutions", str(len(self))),
            ("redundancy", str(self.report["redundancy"])),
            ("solver", str(s["solver"])),
            ("starts", str(s["starts"])),
            ("estimated missing", _short(s["estimated_missing"])),
        ]


class SelfMotion(Result):
    """The self-motion set at a point or pose, component by component (the report's
    ``components``); ``plots()`` draws it."""


class Figure(NamedTuple):
    """One figure of merit: its value, its error estimate, and their unit."""

    value: Optional[float]
    error: Optional[float]
    unit: str

    def __str__(self) -> str:
        if self.value is None:
            return f"n/a {self.unit}"
        return f"{self.value:.6g} ± {(self.error or 0.0):.2g} {self.unit}"


class Evaluation(Result):
    """Figures of merit of a design among obstacles, each with value, error and unit
    (``figures``), the lattice they were measured on (``grid``), and the workspace maps
    (``plots()``)."""

    @property
    def figures(self) -> Dict[str, Figure]:
        """Every named figure with its error estimate and unit, as requirements and study
        columns name them: ``w0``, ``w_free``, ``excluded``, ``occupied``,
        ``singular_interior``, ``sigma_min_median``, ``manipulability_median``, and per
        obstacle ``shadow[NAME]``, ``reach_behind_area[NAME]``, ``reach_behind_depth[NAME]``.
        The report (``report["figures"]``) has the rest (dexterity statistics, the
        singular trap, self-motion counts)."""
        return {name: Figure(value, error, unit) for name, value, error, unit in self._native.arrays["figures"]}

    @property
    def converged(self) -> bool:
        """Whether every error estimate met the tolerance."""
        return bool(self.report["grid"]["converged"])

    def _summary_rows(self) -> List[Tuple[str, str]]:
        return [(k, str(v)) for k, v in self.figures.items()] + [("grid", _grid(self.report["grid"]))]


def _grid(g: Dict[str, Any]) -> str:
    levels = " -> ".join(str(n) for n in g["levels"])
    return f"{levels} nodes per axis, tolerance {g['tolerance']}, converged {g['converged']}"


class Motion(Result):
    """A motion along a task path (``track``, ``plan`` or ``torque``): the report's
    diagnostics as attributes, ``ok`` (the command line's exit status 0), ``plots()``."""

    @property
    def ok(self) -> bool:
        """Whether the motion succeeded (the command line exits 0)."""
        return bool(self._native.arrays["ok"])


class StudyRun:
    """A finished study run: its ``summary`` (as ``redarm study --json`` prints it),
    its directory, and its rows (``results.jsonl``) as dicts."""

    def __init__(self, summary_json: str) -> None:
        self.summary: Dict[str, Any] = json.loads(summary_json)
        self._rows: Optional[List[Dict[str, Any]]] = None
        self._header: Optional[Dict[str, Any]] = None

    @property
    def dir(self) -> str:
        """The run directory."""
        return self.summary["dir"]

    def _read(self) -> None:
        with open(os.path.join(self.dir, "results.jsonl"), encoding="utf-8") as f:
            lines = [json.loads(line) for line in f if line.strip()]
        self._header, self._rows = lines[0], lines[1:]

    @property
    def header(self) -> Dict[str, Any]:
        """The results' header: the study, its parameters and figures with units."""
        if self._header is None:
            self._read()
        assert self._header is not None
        return self._header

    @property
    def rows(self) -> List[Dict[str, Any]]:
        """One dict per design, in index order, as in ``results.jsonl``."""
        if self._rows is None:
            self._read()
        assert self._rows is not None
        return self._rows

    def to_pandas(self) -> Any:
        """The rows as a pandas DataFrame, one column per parameter, figure and error
        (needs pandas, which redarm does not require)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas() needs pandas: pip install pandas") from e
        return pd.read_csv(os.path.join(self.dir, "results.csv"))

    def __len__(self) -> int:
        return len(self.rows)

    def __repr__(self) -> str:
        s = self.summary
        return f"StudyRun(study={s['study']!r}, designs={s['designs']}, ok={s['ok']}, dir={s['dir']!r})"

    def _repr_html_(self) -> str:
        s = self.summary
        ok = [r for r in self.rows if r.get("status") == "ok"]
        best = sorted(ok, key=lambda r: -(r.get("score") or float("-inf")))[:10]
        head = "<tr><th>index</th><th>score</th><th>parameters</th></tr>"
        body = "".join(
            f"<tr><td>{r['index']}</td><td>{_short(r.get('score'))}</td>"
            f"<td>{html.escape(json.dumps(r['parameters'], sort_keys=True))}</td></tr>"
            for r in best
        )
        title = html.escape(f"study {s['study']}: {s['designs']} designs, {s['ok']} ok, in {s['dir']}")
        return f"<div><strong>{title}</strong><table>{head}{body}</table></div>"
