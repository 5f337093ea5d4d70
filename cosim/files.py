"""Writing result files so that nothing half-written is ever left: every file is written to a
temporary name in its folder and renamed when complete, so an interrupted run keeps the previous
file (or none), never a truncated one that a later run would trust.
"""

import os
import tempfile
from pathlib import Path


def _publish(tmp, path):
    """Rename ``tmp`` onto ``path`` with the usual permissions (mkstemp makes files 0600)."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    os.replace(tmp, path)


def atomic_write(path, write):
    """Call ``write(file_object)`` on a temporary text file and rename it to ``path`` when done."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", newline="") as f:
            write(f)
        _publish(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def save_figure(fig, path, dpi=120):
    """Save a matplotlib figure atomically (temporary file in the same folder, then rename)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=dpi)
        _publish(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise
