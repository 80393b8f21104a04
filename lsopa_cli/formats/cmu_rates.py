"""Frame rates of the CMU motion-capture trials (an AMC file carries none).

CMU recorded most trials at 120 fps and some at 60. ``SIXTY_FPS`` lists the 60 fps ones: subject
-> (first, last) trial ranges, taken from the ``framerate`` column of CMU's trial list
(cmu-trials.csv: 326 of its 2,435 trials are at 60 fps). A fact table, so the package needs no
copy of that file.
"""

from __future__ import annotations

import re
from pathlib import Path

CMU_DEFAULT_FPS = 120.0
# Readers' notes write this where the command's frame-rate option goes; ingest puts in the option
# of the command that runs it (--fps for ingest, --fps-a/--fps-b for blend and plot).
FPS_OPTION = "{fps option}"
SIXTY_FPS = {
    33: ((1, 2),),
    34: ((1, 2),),
    42: ((1, 1),),
    60: ((1, 15),),
    61: ((1, 15),),
    62: ((1, 25),),
    74: ((1, 20),),
    75: ((1, 20),),
    77: ((1, 34),),
    79: ((1, 96),),
    80: ((1, 73),),
    87: ((1, 5),),
    88: ((1, 11),),
    89: ((1, 6),),
    136: ((19, 19),),
}

_TRIAL = re.compile(r"(\d+)_(\d+)")


def cmu_trial(path) -> tuple[int, int] | None:
    """(subject, trial) of a CMU-named file (``SS_TT.amc``), or None."""
    m = _TRIAL.fullmatch(Path(path).stem)
    return (int(m.group(1)), int(m.group(2))) if m else None


def amc_rate(path) -> tuple[float, str]:
    """(fps, note) for an AMC without a given rate: 60 for a CMU trial listed at 60 fps, else
    CMU's 120, with a note saying which and why."""
    trial = cmu_trial(path)
    if trial is not None and any(a <= trial[1] <= b for a, b in SIXTY_FPS.get(trial[0], ())):
        return 60.0, (f"read at 60 fps: CMU recorded trial {trial[0]:02d}_{trial[1]:02d} at 60 fps "
                      f"(give {FPS_OPTION} to override)")
    return CMU_DEFAULT_FPS, ("frame rate assumed 120 fps: an AMC file carries none and 120 is CMU's "
                             f"rate for most trials (give {FPS_OPTION} if this one differs)")
