"""Output paths that a run can neither destroy nor share: checks before any work, one writer per path, and a
partial file moved into place only when it is at least as good as what it replaces.

A run writes `<stem>.partial.h5` beside its target under a lock file `<target>.lock` (its holder's pid, host,
command and start time). When the run ends the partial file becomes the target if the run succeeded, or if the
target is missing or itself not a successful trajectory, or if the user asked to replace it; otherwise the good
target stays and the new file is kept as `<stem>.<status>.h5`. No JAX here.
"""

from __future__ import annotations

import datetime
import json
import os
import socket
import sys
import tempfile

from ..errors import TransientError

SUCCESS = ("steady", "t_end")
NAME_MAX = 255
SUFFIX_ROOM = 32  # room for the longest ".<status>.h5" a kept file gets


class OutputError(TransientError, ValueError):
    """An output path that cannot or must not be written (names the path and why)."""


class OutputBusy(OutputError):
    """Another live process holds the output path's lock."""


def partial_path(target: str) -> str:
    """Where a run writes while it is under way."""
    stem, _ = os.path.splitext(target)
    return stem + ".partial.h5"


def kept_path(target: str, status: str) -> str:
    """Where a finished run's file goes when it must not replace a good target."""
    stem, _ = os.path.splitext(target)
    return f"{stem}.{status}.h5"


def check_output_path(path: str, protected=()) -> str:
    """The output path (normalised, relative if given so), or an OutputError naming it and why it cannot be a trajectory file: empty, a
    folder, under a regular file, too long a name, in a folder that cannot be written, an existing file that is
    not an HDF5 file (a scenario, say), or one of `protected`, (path, what it is) pairs: the command's inputs, which
    a run never writes over (its scenario files, a restart's source trajectory)."""
    if not path or not str(path).strip():
        raise OutputError("output path is empty: allowed a file name such as outputs/run.h5")
    path = os.path.normpath(str(path))  # as the user wrote it (relative stays relative), for messages and results
    target = os.path.abspath(path)
    for p, what in protected:
        same = os.path.abspath(p) == target or (
            os.path.exists(p) and os.path.exists(target) and os.path.samefile(p, target)
        )
        if same:
            raise OutputError(f"output path {path!r} is {what} {p!r}: allowed another file (.h5)")
    if os.path.isdir(target):
        raise OutputError(
            f"output path {path!r} is a folder: allowed a file name inside it, e.g. {path.rstrip('/')}/run.h5"
        )
    name = os.path.basename(target)
    if len(name) + SUFFIX_ROOM > NAME_MAX:
        raise OutputError(
            f"output path {path!r}: its file name has {len(name)} characters, allowed at most {NAME_MAX - SUFFIX_ROOM} "
            f"(the run also writes {os.path.basename(partial_path(name))!r} and may keep <name>.<status>.h5)"
        )
    folder = os.path.dirname(target)
    existing = folder
    while not os.path.exists(existing):
        existing = os.path.dirname(existing)
    if not os.path.isdir(existing):
        raise OutputError(f"output path {path!r} lies under {existing!r}, which is a file, not a folder")
    why = unwritable(existing)
    if why:
        raise OutputError(f"output path {path!r}: folder {existing!r} cannot be written ({why})")
    if os.path.exists(target) and not _is_hdf5(target):
        raise OutputError(
            f"output path {path!r} exists and is not an HDF5 file: refusing to replace it "
            f"(allowed a new name or an earlier trajectory)"
        )
    return path


def unwritable(folder: str) -> str | None:
    """Why a file cannot be created in `folder` (the system's reason), or None: what a file created there says, not
    what the permission bits suggest (root, /proc)."""
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=".transient-probe-")
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        return e.strerror or str(e)
    return None


def _is_hdf5(path: str) -> bool:
    try:
        with open(path, "rb") as f:
            head = f.read(8)
    except OSError:
        return False
    return head == b"\x89HDF\r\n\x1a\n" or os.path.getsize(path) == 0


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class OutputLock:
    """Exclusive right to write one output path (a lock file created with O_EXCL); a lock whose holder is
    dead (same host) is taken over. Use as a context manager."""

    def __init__(self, target: str):
        self.target = os.path.abspath(target)
        self.path = self.target + ".lock"
        self.held = False

    def acquire(self) -> OutputLock:
        os.makedirs(os.path.dirname(self.target), exist_ok=True)
        me = {
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "command": " ".join(sys.argv),
            "since": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        }
        for _ in range(3):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                holder = self.live_holder()
                if holder:
                    raise OutputBusy(
                        f"output {self.target!r} is being written by pid {holder.get('pid')} on {holder.get('host')} "
                        f"({holder.get('command')!r}, since {holder.get('since')}); wait for it or choose another -o"
                    ) from None
                try:  # a stale lock (its holder died) or an unreadable one being written: take over
                    os.unlink(self.path)
                except FileNotFoundError:
                    pass
                continue
            except OSError as e:
                raise OutputError(f"output {self.target!r}: cannot create its lock file ({e.strerror})") from None
            with os.fdopen(fd, "w") as f:
                json.dump(me, f)
            self.held = True
            return self
        raise OutputBusy(f"output {self.target!r}: its lock file {self.path!r} keeps changing hands")

    def live_holder(self) -> dict | None:
        """The lock's holder if it is a live process (on another host: assumed live), else None."""
        holder = self._holder()
        if holder and (holder.get("host") != socket.gethostname() or _alive(int(holder.get("pid", -1)))):
            return holder
        return None

    def _holder(self) -> dict | None:
        try:
            with open(self.path) as f:
                return json.load(f)
        except (OSError, ValueError):
            return None

    def release(self) -> None:
        if self.held:
            try:
                os.unlink(self.path)
            except FileNotFoundError:
                pass
            self.held = False

    def __enter__(self) -> OutputLock:
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


def place(target: str, status: str, replace: bool = False) -> tuple[str, str]:
    """Move the finished partial file into place; returns (its final path, a sentence saying what was done)."""
    partial = partial_path(target)
    if status in SUCCESS or replace or not os.path.exists(target) or not _successful(target):
        os.replace(partial, target)
        return target, ""
    kept = kept_path(target, status)
    os.replace(partial, kept)
    return (
        kept,
        f"kept the earlier successful {target!r}; this run's file ({status}) is {kept!r} (--replace to overwrite)",
    )


def write_json(path: str, obj, **dump) -> None:
    """Write obj as JSON to path atomically: into a temporary file beside it, then renamed over it, so that a reader,
    a second writer or an interrupt never sees half a record."""
    folder = os.path.dirname(os.path.abspath(path))
    with tempfile.NamedTemporaryFile("w", dir=folder, prefix=os.path.basename(path) + ".", delete=False) as f:
        try:
            json.dump(obj, f, **dump)
        except BaseException:
            f.close()
            os.unlink(f.name)
            raise
    os.replace(f.name, path)


def _successful(path: str) -> bool:
    """Whether a file is a complete trajectory of a successful run (then only a successful run may replace it)."""
    try:
        import h5py

        with h5py.File(path, "r") as f:
            return f.attrs.get("status") in SUCCESS and len(f["trajectory/t"]) > 0
    except (OSError, KeyError, ValueError):  # unreadable, truncated, not a trajectory: nothing good to keep
        return False


__all__ = [
    "OutputBusy",
    "OutputError",
    "OutputLock",
    "check_output_path",
    "kept_path",
    "partial_path",
    "place",
    "write_json",
]
