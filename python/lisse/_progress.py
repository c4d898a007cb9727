"""progress= on long calls (subdivide, SubdivisionPlan, SubdivisionSurface.tessellate and
closest_point, lisse.read).

Accepted values:
  - None or False: no report (the default).
  - True: a tqdm bar (``tqdm.auto``) when tqdm is installed (``pip install lisse[progress]``).
    Without tqdm there is no bar and one RuntimeWarning per process says why; the call itself
    runs as usual (a missing bar is no reason to lose the work).
  - a callable ``progress(done, total)``: called from the calling thread while the C++ work
    runs (the GIL is taken back only for it, never on a worker thread), at most about ten
    times a second, with integers; ``done`` never decreases and the last call has
    ``done == total``. ``total`` may grow while the work discovers more (a new level, a new
    evaluation pass). An exception raised by the callable stops the call and propagates.

The C++ side is lisse/core/progress.hpp; the bindings take the callable (or None)."""
from __future__ import annotations

import contextlib
import warnings

_warned_no_tqdm = False


class _Bar:
    """A callable(done, total) that draws a tqdm bar, made on the first report."""

    def __init__(self, tqdm, description):
        self._tqdm, self._description, self._bar = tqdm, description, None

    def __call__(self, done, total):
        if self._bar is None:
            self._bar = self._tqdm(total=total, desc=self._description, unit_scale=True,
                                   leave=False)
        if self._bar.total != total:
            self._bar.total = total
        self._bar.update(done - self._bar.n)

    def close(self):
        if self._bar is not None:
            self._bar.close()


@contextlib.contextmanager
def reporter(progress, description):
    """-> None or the callable(done, total) to hand to the binding; closes a bar at the end.
    Raises TypeError for any other value of progress."""
    global _warned_no_tqdm
    if progress is None or progress is False:
        yield None
        return
    if progress is True:
        try:
            from tqdm.auto import tqdm
        except ImportError:
            if not _warned_no_tqdm:
                _warned_no_tqdm = True
                warnings.warn("progress=True draws its bar with tqdm, which is not installed "
                              "(pip install tqdm); running without a bar", RuntimeWarning,
                              stacklevel=4)
            yield None
            return
        bar = _Bar(tqdm, description)
        try:
            yield bar
        finally:
            bar.close()
        return
    if callable(progress):
        yield progress
        return
    raise TypeError(f"progress: expected True, False, None or a callable(done, total), "
                    f"got {type(progress).__name__}")
