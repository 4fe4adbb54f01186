"""Where results go: destination checks before set-up, fresh run folders, MuJoCo's log.

Destinations are checked before anything is built (`check_output_dir`,
`check_output_file`): an empty name, a name component over the system limit, a path
under a regular file, an existing file given as a folder (or a folder given as a file),
a place that cannot be written — each an `InputError` naming the argument.

A run folder is fresh (`RunFolderBuild`): the run writes into a new folder beside the
destination (``.<name>.pancat-build-<pid>``), and when it ends (also after a divergence
or an interruption) that folder replaces the destination whole, so results of two runs
never mix. A destination that exists and is not empty must be a pancat run folder (it
holds ``summary.json`` and only files a run writes, recordings ``*.rrd`` included; a
killed run never touched it: it was building beside); files another writer put into the
destination during the run (a ``--rerun`` recording inside ``--out``) are carried over;
anything else is refused, and nothing in it is touched. Build folders left by a killed
process (its pid no longer alive) are removed at the next start.

MuJoCo writes warnings to ``MUJOCO_LOG.TXT`` in the working directory by default;
`mujoco_log_to(folder)` sends them into the run folder, `mujoco_log_to(None)` nowhere
(console only).
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
from collections.abc import Iterator
from pathlib import Path

from pancat.errors import InputError

_RUN_FILES = re.compile(r"^(summary\.json|timeseries\.(parquet|csv)|contact_force.*\.png|"
                        r"MUJOCO_LOG\.TXT|.*\.rrd|\..*\.tmp)$")
"""Names a run writes into its folder (`pancat.recorders.FileRecorder`)."""
_BUILD = re.compile(r"^\.(?P<name>.+)\.pancat-(build|old)-(?P<pid>\d+)$")


def _name_max(folder: Path) -> int:
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):
        return 255


def _first_existing(path: Path) -> Path:
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _check_path_text(text: str | Path, arg: str) -> Path:
    if text is None or str(text).strip() == "":
        raise InputError(arg, None, "must not be empty (give a folder name)")
    path = Path(os.path.expanduser(str(text)))
    for part in path.parts:
        limit = _name_max(_first_existing(path.absolute()))
        if len(os.fsencode(part)) > limit:
            raise InputError(arg, str(text), f"the name component {part[:20]!r}... is longer "
                             f"than the system's limit of {limit} bytes")
    return path


def _check_creatable(path: Path, arg: str, text: str) -> None:
    """The first existing ancestor must be a folder we can write into."""
    anc = _first_existing(path.absolute())
    if anc != path.absolute():
        if not anc.is_dir():
            raise InputError(arg, text, f"cannot be created: {anc} is a file, not a folder")
        if not os.access(anc, os.W_OK | os.X_OK):
            raise InputError(arg, text, f"cannot be created: no permission to write in {anc}")


def check_output_dir(text: str | Path, arg: str = "--out", run_folder: bool = False) -> Path:
    """Check an output folder before any work; returns it as a Path.

    Args:
        text: the folder as given.
        arg: the option's name, for the message.
        run_folder: the destination of one run: if it exists and is not empty it must be
            a pancat run folder (it will be replaced whole).

    Raises:
        InputError: naming `arg` (see the module docstring).
    """
    path = _check_path_text(text, arg)
    s = str(text)
    if path.exists():
        if not path.is_dir():
            raise InputError(arg, s, "exists and is a file, not a folder")
        if not os.access(path, os.W_OK | os.X_OK):
            raise InputError(arg, s, "no permission to write in this folder")
        if run_folder:
            if Path.cwd().resolve().is_relative_to(path.resolve()):
                raise InputError(arg, s, "is the working directory (or holds it): a run "
                                         "replaces its folder whole; give a sub-folder")
            check_replaceable_run_folder(path, arg)
    else:
        _check_creatable(path, arg, s)
    if run_folder and not os.access(_first_existing(path.absolute().parent), os.W_OK):
        raise InputError(arg, s, "the parent folder is not writable (the run is built "
                                 "beside its destination, then swapped in)")
    return path


def check_output_file(text: str | Path, arg: str, suffix: str | None = None) -> Path:
    """Check an output file before any work (suffix, folder, writable); returns the Path.

    Raises:
        InputError: naming `arg`.
    """
    path = _check_path_text(text, arg)
    s = str(text)
    if suffix is not None and path.suffix != suffix:
        raise InputError(arg, s, f"the file name must end in {suffix}")
    if path.is_dir():
        raise InputError(arg, s, "is a folder, not a file")
    if path.exists():
        if not os.access(path, os.W_OK):
            raise InputError(arg, s, "exists and is not writable")
    else:
        _check_creatable(path, arg, s)
    return path


def is_run_folder(path: Path) -> bool:
    """A pancat run folder: has summary.json, and only files a run writes."""
    names = [p.name for p in path.iterdir()]
    return "summary.json" in names and all(_RUN_FILES.match(n) for n in names)


def check_replaceable_run_folder(path: Path, arg: str | None = "--out") -> None:
    """Refuse a non-empty folder that is not a pancat run folder (see module docstring)."""
    if not path.is_dir():
        return
    names = sorted(p.name for p in path.iterdir())
    if not names or is_run_folder(path):
        return
    foreign = [n for n in names if not _RUN_FILES.match(n)]
    what = f"it holds {foreign[0]!r}" if foreign else "it has no summary.json"
    raise InputError(arg, str(path), f"not empty and not a pancat run folder ({what}); "
                                     "nothing in it is replaced: give an empty or new folder")


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def clean_stale_builds(dest: Path) -> list[Path]:
    """Remove build/old folders of `dest` left by processes that no longer run."""
    removed: list[Path] = []
    parent = dest.absolute().parent
    if not parent.is_dir():
        return removed
    for p in parent.iterdir():
        m = _BUILD.match(p.name)
        if m and m["name"] == dest.name and not _pid_alive(int(m["pid"])):
            shutil.rmtree(p, ignore_errors=True)
            removed.append(p)
    return removed


class RunFolderBuild:
    """Build a run folder beside its destination, then swap it in whole.

    Args:
        dest: the run folder.
    """

    def __init__(self, dest: str | Path):
        self.dest = Path(dest).absolute()
        parent = self.dest.parent
        self.build_dir = parent / f".{self.dest.name}.pancat-build-{os.getpid()}"
        self._old = parent / f".{self.dest.name}.pancat-old-{os.getpid()}"

    def start(self) -> Path:
        """Refuse a foreign destination, clean stale builds, create the build folder."""
        check_replaceable_run_folder(self.dest, None)
        self._before = ({p.name: p.stat().st_mtime_ns for p in self.dest.iterdir()}
                        if self.dest.is_dir() else {})  # what the previous run left
        clean_stale_builds(self.dest)
        shutil.rmtree(self.build_dir, ignore_errors=True)
        self.build_dir.mkdir(parents=True)
        return self.build_dir

    def _carry_over(self) -> None:
        """Move into the build what other writers put in the destination during this run
        (e.g. a recording given as ``--rerun DIR/run.rrd``), so the swap keeps it."""
        if not self.dest.is_dir():
            return
        before = getattr(self, "_before", None)
        for p in self.dest.iterdir():
            target = self.build_dir / p.name
            new = before is not None and before.get(p.name) != p.stat().st_mtime_ns
            if not target.exists() and new:  # written (or rewritten) during this run
                os.replace(p, target)

    def commit(self) -> Path:
        """Replace the destination by the build folder (the old one is removed)."""
        for tmp in self.build_dir.glob(".*.tmp"):
            tmp.unlink(missing_ok=True)
        self._carry_over()
        if self.dest.exists():
            os.replace(self.dest, self._old)
        os.replace(self.build_dir, self.dest)
        shutil.rmtree(self._old, ignore_errors=True)
        return self.dest


@contextlib.contextmanager
def mujoco_log_to(folder: str | Path | None) -> Iterator[None]:
    """MuJoCo's log file inside `folder` (None: no file) for the duration, then restored."""
    import mujoco

    cfg = mujoco.MjLogConfig.get()
    old = (cfg.logfile, cfg.logto_file)
    set_mujoco_log(folder)
    try:
        yield
    finally:
        cfg = mujoco.MjLogConfig.get()
        cfg.logfile, cfg.logto_file = old
        cfg.set()


def set_mujoco_log(folder: str | Path | None) -> None:
    """Send MuJoCo's log file into `folder` (``MUJOCO_LOG.TXT``), or nowhere (None)."""
    import mujoco

    cfg = mujoco.MjLogConfig.get()
    if folder is None:
        cfg.logto_file = False
    else:
        cfg.logfile = str(Path(folder).absolute() / "MUJOCO_LOG.TXT")
        cfg.logto_file = True
    cfg.set()
