"""Writing result files so that nothing half-written is ever left: every file is written to a
temporary name in its folder and renamed when complete, so an interrupted run keeps the previous
file (or none), never a truncated one that a later run would trust.

Files written inside :func:`published_together` are renamed only when every one of them is
complete: a run publishes all its files or none. :func:`output_folder` creates a run's folder and
removes it again (with the parents it created) when the run fails before publishing.
"""

import contextlib
import contextvars
import os
import stat
import tempfile
from pathlib import Path

# (temporary file, final path) pairs of the publication in progress, or None outside one
_PENDING = contextvars.ContextVar("pending_files", default=None)


def _publish(tmp, path):
    """Rename ``tmp`` onto ``path`` with the usual permissions (mkstemp makes files 0600), or
    queue the rename when a :func:`published_together` block is open."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    pending = _PENDING.get()
    if pending is None:
        os.replace(tmp, path)
    else:
        pending.append((tmp, Path(path)))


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


def check_targets(paths):
    """ValueError if one of ``paths`` exists and is not a regular file (it cannot be replaced)."""
    for path in map(Path, paths):
        if path.exists() and not stat.S_ISREG(path.stat().st_mode):
            raise ValueError(f"cannot write {path}: it exists and is not a regular file (a folder?)")


@contextlib.contextmanager
def published_together():
    """Inside the block, :func:`atomic_write` and :func:`save_figure` only write temporary files;
    they are renamed onto their paths, in the order written, when the block ends without an
    error, and all removed otherwise. An OSError while writing (a full disk) becomes a
    ValueError saying that nothing was written."""
    pending = []
    token = _PENDING.set(pending)
    try:
        try:
            yield
        except OSError as exc:
            where = Path(exc.filename).parent if exc.filename else "the output folder"
            raise ValueError(f"cannot write the results into {where}: "
                             f"{exc.strerror or exc}; nothing was written") from None
        check_targets(path for _, path in pending)
        for tmp, path in pending:
            os.replace(tmp, path)
        pending.clear()
    finally:
        _PENDING.reset(token)
        for tmp, _ in pending:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


@contextlib.contextmanager
def output_folder(path):
    """Create the output folder ``path`` (and missing parents) and check it is writable; yield it
    as a Path. If the block fails, the folders created here are removed again when empty."""
    if not str(path).strip():
        raise ValueError("the output folder must not be empty (use --out . for this folder)")
    folder = Path(path)
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"cannot write to output folder {folder}: it exists and is not a folder")
    created = [p for p in (folder, *folder.parents) if not p.exists()]
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        _remove_empty(created)
        raise ValueError(f"cannot write to output folder {folder}: {exc.strerror}") from None
    try:
        yield folder
    except BaseException:
        _remove_empty(created)
        raise


def _remove_empty(folders):
    for p in folders:                 # deepest first
        with contextlib.suppress(OSError):
            p.rmdir()
