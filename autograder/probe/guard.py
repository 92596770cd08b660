"""The probe's audit hook: refuse what a submission has no business doing.

``install`` adds a ``sys.addaudithook`` hook right before the submission is
imported; a hook cannot be removed. It refuses, with a PermissionError:

- opening files outside the working directory, except reading the
  interpreter's standard library and site-packages, and never the kit's own
  files (the judge, the oracle, ``solutions/``, the tests);
- writing anywhere but the working directory, opening directories (the
  door to ``dir_fd`` tricks), devices and fifos, creating symlinks;
- starting processes (``subprocess``, ``os.system``, ``fork``, ``exec``,
  ``posix_spawn``), signalling other processes, sub-interpreters;
- sockets and every other network client; ``ctypes``;
- tracing, profiling and heap walks (``gc.get_objects`` and friends), which
  would reach the hook's own state, and raising rlimits.

The hook keeps its whole state in its default arguments and never looks up
a global or builtin name, calls no Python function and touches no object of
the submission: patching builtins, ``os`` or this module changes nothing it
does (``test_security.py`` checks its bytecode for global lookups).

An audit hook is not a security boundary (native code, e.g. ``ctypes``,
which numpy has already imported, can get round it). It makes the ordinary
ways fail loudly; the kernel layers (Landlock, the unprivileged user, the
network namespace, rlimits) hold when it is bypassed. See docs/security.md.
"""

from __future__ import annotations

import os
import posix
import sys
from dataclasses import dataclass

# Events refused outright.
DENIED_EVENTS = frozenset({
    "os.system", "os.exec", "os.posix_spawn", "os.spawn", "os.fork", "os.forkpty",
    "subprocess.Popen", "pty.spawn", "os.startfile", "os.killpg", "signal.pthread_kill",
    "cpython.PyInterpreterState_New", "sys.settrace", "sys.setprofile",
    "sys._current_frames", "sys._current_exceptions", "gc.get_objects", "gc.get_referrers",
    "gc.get_referents", "code.__new__", "resource.setrlimit", "resource.prlimit",
    "fcntl.ioctl", "builtins.breakpoint", "os.symlink", "os.chdir", "os.chroot",
    "shutil.unpack_archive", "shutil.make_archive", "urllib.Request", "webbrowser.open",
    "os.add_dll_directory",
})
DENIED_PREFIXES = ("socket.", "ctypes.", "sqlite3.", "syslog.", "http.client.", "ftplib.",
                   "smtplib.", "imaplib.", "poplib.", "nntplib.", "telnetlib.", "ensurepip.",
                   "_winapi.", "winreg.", "msvcrt.")
# Modules that may not be loaded (the event fires only for a real load).
DENIED_IMPORTS = frozenset({"_xxsubinterpreters", "_xxinterpchannels", "_posixsubprocess",
                            "_ctypes", "_socket", "pty"})
DENIED_IMPORT_PREFIXES = ("autograder.", "ctypes.", "multiprocessing.", "solutions.")
DENIED_IMPORT_NAMES = frozenset({"autograder", "ctypes", "multiprocessing", "solutions"})
# Events whose first argument is a path to read as a directory listing.
LISTING_EVENTS = frozenset({"os.listdir", "os.scandir", "os.listxattr", "os.getxattr"})
# Events that change the file system at their first path, or at their first two.
CHANGE_ONE = frozenset({"os.chmod", "os.chown", "os.mkdir", "os.remove", "os.rmdir",
                        "os.truncate", "os.utime", "os.setxattr", "os.removexattr",
                        "os.chflags", "os.lchflags", "shutil.chown", "shutil.rmtree",
                        "tempfile.mkdtemp", "tempfile.mkstemp"})
CHANGE_TWO = frozenset({"os.link", "os.rename", "shutil.copyfile", "shutil.copymode",
                        "shutil.copystat", "shutil.copytree", "shutil.move"})
WRITE_FLAGS = os.O_WRONLY | os.O_RDWR | os.O_CREAT | os.O_TRUNC | os.O_APPEND
MAX_SYMLINKS = 40


@dataclass(frozen=True)
class Policy:
    """What the hook allows.

    Attributes
    ----------
    workdir : str
        The run's working directory (resolved): readable and writable.
    library : tuple of str
        Trees readable (resolved): the standard library and site-packages.
    hidden : tuple of str
        Trees never readable; where a hidden and a library tree nest, the
        deeper one decides.
    pid : int
        The probe's own pid (the only process it may signal).
    """

    workdir: str
    library: tuple[str, ...]
    hidden: tuple[str, ...]
    pid: int


def install(policy: Policy) -> None:
    """Seal the preloaded process-spawning module, then add the hook."""
    _seal_modules()
    sys.addaudithook(make_hook(policy))


def _seal_modules() -> None:
    """Drop the loaded ``_posixsubprocess``: its fork_exec raises no event.

    subprocess imported it at load time (matplotlib imports subprocess); with
    the module gone from sys.modules and from subprocess, reaching it means a
    fresh import, which the hook refuses.
    """
    sys.modules.pop("_posixsubprocess", None)
    subprocess = sys.modules.get("subprocess")
    if subprocess is not None:
        subprocess._fork_exec = None
        subprocess._posixsubprocess = None


def make_hook(policy: Policy):
    """Return the hook function for ``policy`` (see the module docstring)."""
    work = (policy.workdir.rstrip("/") + "/",)
    library = tuple(p.rstrip("/") + "/" for p in policy.library)
    hidden = tuple(p.rstrip("/") + "/" for p in policy.hidden)

    def hook(event, args, *, _work=work, _library=library, _hidden=hidden,
             _cwd=policy.workdir, _pid=policy.pid, _wflags=WRITE_FLAGS,
             _denied=DENIED_EVENTS, _denied_prefixes=DENIED_PREFIXES,
             _denied_imports=DENIED_IMPORTS, _denied_import_names=DENIED_IMPORT_NAMES,
             _denied_import_prefixes=DENIED_IMPORT_PREFIXES, _listing=LISTING_EVENTS,
             _one=CHANGE_ONE, _two=CHANGE_TWO, _max_links=MAX_SYMLINKS,
             _type=type, _str=str, _bytes=bytes, _int=int, _len=len, _issubclass=issubclass,
             _copy_str=str.__getitem__, _copy_bytes=bytes.__getitem__, _all=slice(None),
             _lstat=posix.lstat, _stat=posix.stat, _readlink=posix.readlink,
             _Denied=PermissionError, _OSError=OSError, _ValueError=ValueError):
        # Which paths to check, and how: "r"/"w" open a file, "l" lists a
        # directory, "c" changes the file system.
        if event == "open":
            if _len(args) < 3:
                raise _Denied("sandbox: malformed open")
            flags = args[2]
            checks = ((args[0], "w" if _type(flags) is _int and flags & _wflags else "r"),)
        elif event in _listing:
            checks = ((args[0] if _len(args) else None, "l"),)
        elif event in _one:
            checks = ((args[0] if _len(args) else None, "c"),)
        elif event in _two:
            if _len(args) < 2:
                raise _Denied(f"sandbox: malformed {event}")
            checks = ((args[0], "c"), (args[1], "c"))
        elif event == "import":
            name = args[0] if _len(args) else None
            if _type(name) is not _str:
                raise _Denied("sandbox: malformed import")
            if (name in _denied_imports or name in _denied_import_names
                    or name.startswith(_denied_import_prefixes)):
                raise _Denied(f"sandbox: importing {name} is not allowed")
            return
        elif event == "os.kill":
            if _len(args) < 1 or _type(args[0]) is not _int or args[0] != _pid:
                raise _Denied("sandbox: signalling other processes is not allowed")
            return
        elif event in _denied or event.startswith(_denied_prefixes):
            raise _Denied(f"sandbox: {event} is not allowed")
        else:
            return
        for raw, need in checks:
            kind = _type(raw)
            if kind is _int:
                continue  # a file descriptor the process already holds
            if raw is None:
                raw = "."
            elif kind is _str:
                pass
            elif kind is _bytes:
                raw = raw.decode("utf-8", "surrogateescape")
            elif _issubclass(kind, _str):  # the real type: no __class__ trick
                raw = _copy_str(raw, _all)  # the characters, not the subclass
            elif _issubclass(kind, _bytes):
                raw = _copy_bytes(raw, _all).decode("utf-8", "surrogateescape")
            else:
                raise _Denied(f"sandbox: {event} accepts only str or bytes paths here")
            if "\x00" in raw:
                raise _Denied("sandbox: NUL in a path")
            if not raw.startswith("/"):
                raw = _cwd + "/" + raw
            # Resolve like os.path.realpath, with C functions only.
            pending = raw.split("/")
            pending.reverse()
            resolved = ""
            links = 0
            while pending:
                name = pending.pop()
                if name == "" or name == ".":
                    continue
                if name == "..":
                    resolved = resolved[:resolved.rfind("/")] if resolved else ""
                    continue
                candidate = resolved + "/" + name
                try:
                    mode = _lstat(candidate).st_mode
                except (_OSError, _ValueError):
                    mode = 0
                if (mode & 0o170000) == 0o120000:
                    links += 1
                    if links > _max_links:
                        raise _Denied("sandbox: too many symbolic links")
                    target = _readlink(candidate)
                    if target.startswith("/"):
                        resolved = ""
                    parts = target.split("/")
                    parts.reverse()
                    pending.extend(parts)
                    continue
                resolved = candidate
            full = resolved + "/"
            if full.startswith(_work):
                zone = "work"
            else:
                if need != "r" and need != "l":
                    raise _Denied(f"sandbox: {event} outside the working directory "
                                  "is not allowed")
                depth_lib = -1
                for root in _library:
                    if full.startswith(root) and _len(root) > depth_lib:
                        depth_lib = _len(root)
                depth_hidden = -1
                for root in _hidden:
                    if full.startswith(root) and _len(root) > depth_hidden:
                        depth_hidden = _len(root)
                if depth_lib <= depth_hidden:
                    raise _Denied(f"sandbox: {event} of {resolved or '/'} is not allowed")
                zone = "library"
            if need == "r" or need == "w":
                try:
                    mode = _stat(resolved or "/").st_mode & 0o170000
                except (_OSError, _ValueError):
                    mode = 0  # it does not exist: let open() say so
                if mode != 0 and mode != 0o100000:
                    raise _Denied(f"sandbox: only regular files may be opened ({zone})")

    return hook
