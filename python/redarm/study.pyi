import os
from typing import Callable, Optional, Union

from ._results import StudyRun as StudyRun

def run(
    study: Union[str, "os.PathLike[str]"],
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    *,
    resume: bool = False,
    force: bool = False,
    threads: Optional[int] = None,
    report: bool = False,
    progress: Optional[Callable[[int, int], None]] = None,
) -> StudyRun:
    """Run (or with resume=True continue) a design study."""
