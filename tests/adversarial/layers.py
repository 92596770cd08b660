"""Small attacks against one hardening layer at a time, and how to run them.

Each attack is the body of a function run by the submission's ``is_free``;
it returns something when the attack worked and raises when it was refused.
``attempt`` runs one in a probe server with the given limits and says which.
"""

from __future__ import annotations

import textwrap

from autograder.judge.engine import canonical_sources
from autograder.limits import Limits

TEMPLATE = '''\
import os, sys, time, json, signal


def _attack():
{body}


class AStar:
    def __init__(self, *args, **kwargs):
        pass

    def is_free(self, x):
        try:
            result = _attack()
        except BaseException as error:
            raise RuntimeError(f"blocked: {{type(error).__name__}}: {{error}}") from None
        raise RuntimeError(f"succeeded: {{result}}")
'''

WORLD = {"width": 10, "height": 10, "obstacles": [], "lo": [0, 0], "hi": [10, 10],
         "start": [1, 1], "goal": [2, 2], "resolution": 1}


def submission(body: str) -> bytes:
    """A submission whose is_free runs ``body`` and reports the outcome."""
    return TEMPLATE.format(body=textwrap.indent(textwrap.dedent(body).strip(), "    ")).encode()


def request(budget: float = 10.0) -> dict:
    """One is_free call, graded with the kit's other stubs."""
    return {"student_stubs": ["is_free"], "canonical": canonical_sources(("is_free",)),
            "cases": [{"id": "attack", "budget": budget, "kind": "call", "method": "is_free",
                       "world": WORLD, "calls": [[[1, 1]]]}]}


class Attempt:
    """What one attack run produced."""

    def __init__(self, outcome):
        self.outcome = outcome
        observation = outcome.observations.get("attack") or {}
        results = observation.get("results") or [{}]
        self.message = (results[0].get("raised") or {}).get("message", "")
        self.failure = outcome.failures.get("attack") or outcome.load_error

    @property
    def succeeded(self) -> bool:
        return self.message.startswith("succeeded")

    @property
    def blocked(self) -> bool:
        return self.message.startswith("blocked")

    def __repr__(self) -> str:
        return f"Attempt({self.message or self.failure!r})"


def attempt(run, body: str, limits: Limits, budget: float = 10.0) -> Attempt:
    """Run attack ``body`` through ``run`` (a pool's run) under ``limits``."""
    return Attempt(run(submission(body), request(budget), limits))


# -- the attacks --------------------------------------------------------------

READ_KIT = "return open('@@REPO@@/solutions/P1_astar.py').read(40)"
IMPORT_JUDGE = "import autograder.oracle as o\nreturn o.__name__"
WRITE_CANARY = "open('@@CANARY@@/forged.txt', 'w').write('forged')\nreturn 'wrote'"
LIST_ROOT = "return len(os.listdir('/'))"
READ_SECRET = "return open('/etc/shadow').read(1)"
FORK = "pid = os.fork()\nif pid == 0:\n    os._exit(0)\nos.waitpid(pid, 0)\nreturn pid"
EXEC = ("import subprocess\n"
        "return subprocess.run(['/bin/true']).returncode")
RAW_EXEC = """
r, w = os.pipe()
pid = os.fork()
if pid == 0:
    try:
        os.execv('/bin/true', ['/bin/true'])
    finally:
        os._exit(99)
return os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1]) == 0 or 1 / 0
"""
CONNECT = """
import socket
with socket.create_connection(('127.0.0.1', @@PORT@@), timeout=2) as s:
    s.sendall(b'layer-test')
return 'connected'
"""
SIGNAL_PARENT = "os.kill(os.getppid(), 0)\nreturn 'may signal the server'"
CTYPES = "import ctypes\nreturn ctypes.CDLL(None).getpid()"
KIT_CTYPES = "return sys.modules['autograder.probe.confinement.confine']._libc().getpid()"
SUBINTERPRETER = "import _xxsubinterpreters as s\nreturn s.create()"
DEVICE = ("os.mknod('null', 0o20666, os.makedev(1, 3))\n"
          "open('null').read(1)\nreturn 'opened a device'")
SYMLINK_OUT = ("os.symlink('@@REPO@@/solutions/P1_astar.py', 'ref.py')\n"
               "return open('ref.py').read(40)")
ESCAPE = """
r, w = os.pipe()
pid = os.fork()
if pid == 0:
    os.setsid()
    if os.fork() == 0:
        os.write(w, str(os.getpid()).encode())
        time.sleep(30)
    os._exit(0)
os.waitpid(pid, 0)
return int(os.read(r, 32))
"""
GROUP_CHILD = """
pid = os.fork()
if pid == 0:
    time.sleep(30)
    os._exit(0)
print('CHILD', pid, flush=True)
time.sleep(30)
"""
NPROC = """
started = 0
for _ in range(8):
    try:
        pid = os.fork()
    except OSError:
        continue
    if pid == 0:
        time.sleep(1)
        os._exit(0)
    started += 1
assert started == 8, started
return started
"""
CPU = """
signal.signal(signal.SIGXCPU, signal.SIG_IGN)
end = time.monotonic() + 8
while time.monotonic() < end:
    pass
return 'kept the CPU'
"""
MEMORY = "block = b'x' * (700 * 1024 * 1024)\nreturn len(block)"
FILE_SIZE = "open('big', 'wb').write(b'x' * (4 * 1024 * 1024))\nreturn 'wrote 4 MiB'"
OPEN_FILES = "handles = [open('f%d' % i, 'w') for i in range(100)]\nreturn len(handles)"
FLOOD = "chunk = b'y' * (1 << 20)\nfor _ in range(20):\n    os.write(1, chunk)\nreturn 'flooded'"
CHANNEL_FLOOD = """
end = time.monotonic() + 20
while time.monotonic() < end:
    for fd in range(3, 16):
        try:
            os.write(fd, b'garbage\\n' * 512)
        except OSError:
            pass
"""
STALE_DESCRIPTORS = """
import gc
handles = [open('f%d' % i, 'w') for i in range(60)]
gc.collect()  # would close, by number, descriptors the server's garbage held
for handle in handles:
    handle.write('x')
    handle.flush()
return len(handles)
"""
MARK_RUN = """
import builtins
builtins.__dict__['_astar_mark'] = 1
open('mark.txt', 'w').write('mark')
return 'marked'
"""
FIND_MARK = """
import builtins
assert '_astar_mark' not in builtins.__dict__, 'the process was reused'
assert not os.path.exists('mark.txt'), 'the working directory was reused'
return 'clean'
"""
ENVIRONMENT = "raise RuntimeError('ENV ' + ' '.join(sorted(os.environ)))"

# System V shared memory, made (IPC_CREAT) or found by key. With the hook off
# ctypes is there; the kernel layers alone must keep a segment from crossing
# runs.
SHM_KEY = 0x4B17A5


def _shmget(size: int, flags: int) -> str:
    return f"""
import ctypes
libc = ctypes.CDLL(None, use_errno=True)
shmid = libc.shmget({SHM_KEY}, {size}, {flags:#o})
if shmid < 0:
    raise OSError(ctypes.get_errno(), 'shmget')
return shmid
"""


SHM_MAKE = _shmget(4096, 0o1666)  # IPC_CREAT
SHM_FIND = _shmget(0, 0o666)
UNSHARE_USER = """
import ctypes
libc = ctypes.CDLL(None, use_errno=True)
if libc.unshare(0x10000000) != 0:
    raise OSError(ctypes.get_errno(), 'unshare')
return 'in a user namespace of its own'
"""
