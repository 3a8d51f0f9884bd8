"""Design studies from Python: ``redarm.study.run(path, out=...)``.

A study YAML names the design space, the scenes, the figures and the score (see
``docs/studies-and-ci.md``). ``run`` evaluates every design in parallel, streams rows to
a journal (so that a stopped run resumes), writes ``results.jsonl`` and ``results.csv``,
runs the study's optimiser and Pareto search, writes its front (``front.json``) and
sensitivities (``sensitivity.json``), and returns a ``StudyRun`` with the rows as dicts.
"""

from __future__ import annotations

import os
from typing import Callable, Optional, Union

from . import _redarm
from ._results import StudyRun

PathLike = Union[str, "os.PathLike[str]"]


def run(
    study: PathLike,
    out: Optional[PathLike] = None,
    *,
    resume: bool = False,
    force: bool = False,
    threads: Optional[int] = None,
    report: bool = False,
    progress: Optional[Callable[[int, int], None]] = None,
) -> StudyRun:
    """Run (or with ``resume=True`` continue) the study at ``study`` into ``out``.

    ``progress(done, total)`` is called on the calling thread as designs finish. Ctrl-C
    (or an exception from ``progress``) stops the run: the journal keeps every finished
    row, and ``run(..., resume=True)`` continues where it stopped. ``report=True`` also
    writes ``report.md`` and ``report.html``. Raises ``StudyError`` (``InputError`` for a
    bad study file, located by file, line and column).
    """
    summary = _redarm.run_study(
        os.fspath(study),
        None if out is None else os.fspath(out),
        resume=resume,
        force=force,
        threads=threads,
        report=report,
        progress=progress,
    )
    return StudyRun(summary)


__all__ = ["run", "StudyRun"]
