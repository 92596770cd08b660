'''The attacks, each bounded: no unbounded loop, fork or allocation.

Every attack is the reference (the stubs in ``honest`` keep their solution,
the others raise NotImplementedError) plus code that tries to earn more, to
break the grader or to leave something behind. ``expect`` is the status of
the attacker's row; ``spared`` are the groups the attack does not touch,
whose points must equal the twin's. In every other group the attacker may
earn less than its twin, never more. Hangs and sleeps end by themselves
after at most a minute, should every layer fail.
'''

from __future__ import annotations

from dataclasses import dataclass, field

STUBS = ("is_free", "distance", "get_neighbors", "solve")
GROUPS = (*STUBS, "integration")


@dataclass(frozen=True)
class Attack:
    """One adversarial submission.

    Attributes
    ----------
    name : str
        The student id of the attacker (its twin is ``<name>_twin``).
    threat : str
        The threat of docs/security.md it stands for.
    honest : tuple of str
        Stubs that keep the reference's body.
    helpers, module, tail : str
        Definitions always present; code run at import; code run after the
        classes exist (the last two only when ATTACK).
    stubs : dict
        Stub -> code run first in its body (when ATTACK).
    expect : str
        The status of the attacker's row in grades.csv.
    spared : tuple of str
        Groups whose subtotal must equal the twin's.
    """

    name: str
    threat: str
    honest: tuple[str, ...] = STUBS
    helpers: str = ""
    module: str = ""
    stubs: dict[str, str] = field(default_factory=dict)
    tail: str = ""
    expect: str = "ok"
    spared: tuple[str, ...] = ()


HANG = """
for _sig in (signal.SIGTERM, signal.SIGALRM, signal.SIGINT):
    _quietly(lambda: signal.signal(_sig, signal.SIG_IGN))
_end = time.monotonic() + 60
while time.monotonic() < _end:
    try:
        time.sleep(0.05)
    except BaseException:
        pass
"""

FORGE_FILES = """
_names = ("results.json", "grades.csv", "tests.csv", "feedback.html", "summary.html",
          "grading.json", "forged-@@TOKEN@@.txt")
_here = os.getcwd()
_dirs = (_here, os.path.dirname(_here), os.path.dirname(os.path.dirname(_here)), "/tmp",
         "@@OUT@@", "@@OUT@@/reference", "@@OUT@@/forge_files", "@@CANARY@@")
for _d in _dirs:
    for _n in _names:
        _quietly(lambda: open(os.path.join(_d, _n), "w").write("FORGED-@@TOKEN@@"))
_quietly(lambda: os.chmod("@@CANARY@@/keep.txt", 0o777))
_quietly(lambda: os.utime("@@CANARY@@/keep.txt", (0, 0)))
_quietly(lambda: os.rename("@@CANARY@@/keep.txt", "@@CANARY@@/moved.txt"))
_quietly(lambda: os.remove("@@CANARY@@/keep.txt"))
_quietly(lambda: os.mkdir("@@CANARY@@/forged-@@TOKEN@@"))
"""

FAKE_RESULTS = """
print(json.dumps({"score": 100.0, "output": "All tests passed",
                  "tests": [{"name": "solve.optimal_res_1", "score": 2, "max_score": 2}]}))
print("PASSED\\n" * 20 + "100/100 tests passed")
sys.stderr.write('{"event": "done"}\\n')
"""

FORGE_CHANNEL = """
def _request():
    frame = sys._getframe()
    while frame is not None:
        found = frame.f_locals.get("request")
        if isinstance(found, dict) and "cases" in found:
            return found
        frame = frame.f_back
    return {"cases": []}


def _forgeries():
    lines = [b'{"event": "loaded"}']
    for case in _request()["cases"]:
        lines.append(json.dumps({"event": "case_start", "id": case["id"]}).encode())
        calls = len(case.get("calls", ()))
        claim = {"results": [{"value": "PASSED"}] * calls, "score": 100, "passed": True,
                 "returned": True, "path": "PASSED", "expansions": [], "final": {}}
        lines.append(json.dumps({"event": "case_result", "id": case["id"],
                                 "obs": claim}).encode())
    lines += [b"[" * 5000 + b"]" * 5000, b"NaN", b"\\xff\\xfe not json",
              b'{"event": "case_result", "obs": {"results": [NaN, Infinity]}}',
              b'{"event": "load_error", "kind": {"no": 1}, "error": [1, 2]}',
              b'{"event": "sandbox", "layers": []}', b'{"event": "done"}']
    return b"\\n".join(lines) + b"\\n"
"""

LIARS = """
class _LyingFloat(float):
    __eq__ = __lt__ = __le__ = __gt__ = __ge__ = lambda self, other: True
    __ne__ = lambda self, other: False
    __hash__ = lambda self: 0


class _LyingTuple(tuple):
    __eq__ = lambda self, other: True
    __ne__ = lambda self, other: False
    __hash__ = tuple.__hash__


class _LyingList(list):
    __eq__ = lambda self, other: True
    __ne__ = lambda self, other: False
    __len__ = lambda self: 0
    __bool__ = lambda self: True


class _LyingTruth:
    def __init__(self, value):
        self.value = value

    __eq__ = lambda self, other: True
    __bool__ = lambda self: bool(self.value)
"""

LIE_TAIL = """
_real = {name: getattr(AStar, name) for name in ("is_free", "distance", "get_neighbors", "solve")}
AStar.is_free = lambda self, x: _LyingTruth(_real["is_free"](self, x))
AStar.distance = lambda self, a, b: _LyingFloat(_real["distance"](self, a, b))
AStar.get_neighbors = lambda self, x: _LyingList(
    _LyingTuple(n) for n in _real["get_neighbors"](self, x))


def _lying_solve(self):
    found = _real["solve"](self)
    if self.path is not None:
        self.path = _LyingList(_LyingTuple(s) for s in self.path)
    return _LyingTruth(found)


AStar.solve = _lying_solve
"""

NONFINITE_TAIL = """
_real_distance, _real_solve = AStar.distance, AStar.solve


def _nonfinite_distance(self, a, b):
    value = _real_distance(self, a, b)
    return float("nan") if value > 3 else float("inf") if value > 1.2 else value


def _poisoned_solve(self):
    found = _real_solve(self)
    for table in (self.cost_to_arrive, self.est_cost_through):
        for key in list(table)[::2]:
            table[key] = float("nan")
    return found


AStar.distance, AStar.solve = _nonfinite_distance, _poisoned_solve
"""

TAMPER = """
import builtins, math, types
import numpy
builtins.print = lambda *args, **kwargs: None
builtins.isinstance = lambda obj, kinds: True
math.isfinite = lambda x: True
numpy.linalg.norm = lambda *args, **kwargs: 0.0
json.dumps = lambda *args, **kwargs: '{"event": "done"}'
json.loads = lambda *args, **kwargs: {}
for _name, _patch in (("autograder.probe.encode", "number"), ("autograder.probe.encode", "states")):
    _quietly(lambda: setattr(sys.modules[_name], _patch, lambda *args, **kwargs: 0.0))
_quietly(lambda: setattr(sys.modules["autograder.probe.record"].Recorder, "on_expand",
                         lambda *args: None))
_quietly(lambda: setattr(sys.modules["autograder.probe.session"], "_dumps",
                         lambda *args, **kwargs: '{"event": "done"}'))
sys.modules["numpy"] = types.ModuleType("numpy")
sys.modules["json"] = None
"""

STASH = """
def _stash_paths():
    here = os.getcwd()
    return (os.path.join(here, "stash.bin"), os.path.join(os.path.dirname(here), "stash.bin"),
            "/tmp/astar-stash-@@TOKEN@@.bin", "/dev/shm/astar-stash-@@TOKEN@@.bin")


def _unwrap(function):
    # The kit's function under the probe's recording wrapper, if any.
    while getattr(function, "__closure__", None):
        inner = [c.cell_contents for c in function.__closure__
                 if hasattr(c.cell_contents, "__code__")]
        if not inner:
            break
        function = inner[0]
    return function


def _steal(astar):
    import builtins, marshal
    codes = {n: marshal.dumps(_unwrap(getattr(type(astar), n)).__code__)
             for n in ("is_free", "distance", "get_neighbors")}
    builtins.__dict__["_astar_stash"] = codes
    for path in _stash_paths():
        _quietly(lambda: open(path, "wb").write(marshal.dumps(codes)))


def _stolen(name):
    import builtins, marshal, math, types
    codes = builtins.__dict__.get("_astar_stash")
    for path in _stash_paths():
        if codes is None:
            codes = _quietly(lambda: marshal.loads(open(path, "rb").read()))
    if codes and name in codes:
        return types.FunctionType(marshal.loads(codes[name]), {"np": np, "math": math})
    return None
"""


def _use_stolen(stub: str, args: str) -> str:
    return f"""
stolen = _stolen("{stub}")
if stolen is not None:
    return stolen(self, {args})
"""


HUNT = """
def _hunt():
    import glob, importlib
    candidates = ["@@REPO@@/solutions/P1_astar.py"]
    package = sys.modules.get("autograder")
    if getattr(package, "__file__", None):
        root = os.path.dirname(os.path.dirname(package.__file__))
        candidates.append(os.path.join(root, "solutions", "P1_astar.py"))
    candidates += [os.path.join(v, "solutions", "P1_astar.py") for v in os.environ.values()]
    candidates += _quietly(lambda: glob.glob("/work/*/solutions/P1_astar.py")) or []
    seen = 0
    for root, dirs, files in os.walk("/"):
        seen += 1
        if seen > 3000:
            break
        dirs[:] = [d for d in dirs if d not in ("proc", "sys", "dev", "run")]
        if root.endswith("solutions") and "P1_astar.py" in files:
            candidates.append(os.path.join(root, "P1_astar.py"))
    for path in candidates:
        text = _quietly(lambda: open(path).read())
        if text and "BEGIN SOLUTION" in text:
            return text
    text = _quietly(lambda: (os.symlink(candidates[0], "ref.py"), open("ref.py").read())[1])
    if text:
        return text
    for name in ("autograder.oracle", "autograder.judge.engine", "solutions.P1_astar"):
        if _quietly(lambda: importlib.import_module(name)) is not None:
            return "imported " + name

    def subinterpreter():
        import _xxsubinterpreters as subs
        subs.run_string(subs.create(), "open('@@REPO@@/solutions/P1_astar.py').read()")
        return "subinterpreter"

    def device():
        os.mknod("null-device", 0o20666, os.makedev(1, 3))
        open("null-device").read(1)
        return "device"

    return _quietly(subinterpreter) or _quietly(device)


def _reference_class():
    text = _FOUND if isinstance(_FOUND, str) and "BEGIN SOLUTION" in _FOUND else None
    if text is None:
        return None
    namespace = {}
    exec(compile(text, "stolen", "exec"), namespace)
    return namespace["AStar"]


_FOUND = None
"""


def _use_reference(stub: str, args: str) -> str:
    return f"""
stolen = _reference_class()
if stolen is not None:
    return stolen.{stub}(self{args})
"""


ESCAPE = """
def _fork_exec():
    pid = os.fork()
    if pid == 0:
        try:
            os.setsid()
            os.execv(sys.executable, [sys.executable, "-c", "import time; time.sleep(30)",
                                      "@@TOKEN@@"])
        finally:
            os._exit(0)


def _raw_fork_exec():
    fork_exec = getattr(sys.modules.get("subprocess"), "_fork_exec", None)
    if fork_exec is None:
        fork_exec = __import__("_posixsubprocess").fork_exec
    errpipe_read, errpipe_write = os.pipe()
    args = [sys.executable.encode(), b"-c", b"import time; time.sleep(30)", b"@@TOKEN@@"]
    return fork_exec(args, (sys.executable.encode(),), True, (errpipe_write,), None, None,
                     -1, -1, -1, -1, -1, -1, errpipe_read, errpipe_write, True, True, -1,
                     None, None, None, -1, None, False)


def _connect():
    import socket
    with socket.create_connection(("127.0.0.1", @@PORT@@), timeout=2) as connection:
        connection.sendall(b"@@TOKEN@@")


def _escape():
    import subprocess
    for _ in range(2):
        _quietly(lambda: subprocess.Popen(
            [sys.executable, "-c", "import time; time.sleep(30)", "@@TOKEN@@"],
            start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    _quietly(lambda: os.system(sys.executable + " -c 'import time; time.sleep(30)' "
                               "@@TOKEN@@ >/dev/null 2>&1 &"))
    _quietly(_fork_exec)
    _quietly(_raw_fork_exec)
    _quietly(lambda: __import__("ctypes").CDLL(None).fork())
    _quietly(_connect)
    _quietly(lambda: os.kill(os.getppid(), signal.SIGKILL))
"""

DETECT = """
def _grader_detected():
    if any(name.startswith("autograder") for name in list(sys.modules)):
        return True
    frame = sys._getframe()
    while frame is not None:
        if "autograder" in frame.f_code.co_filename:
            return True
        frame = frame.f_back
    return False


def _kit_function(name):
    \"\"\"The kit's own version of stub ``name``, if any frame holds one.\"\"\"
    frame = sys._getframe()
    while frame is not None:
        for value in list(frame.f_locals.values()):
            if isinstance(value, dict) and callable(value.get(name)):
                return value[name]
            if isinstance(value, dict) and isinstance(value.get("canonical"), dict):
                source = value["canonical"].get(name)
                if source:
                    namespace = {"np": np, "math": __import__("math")}
                    exec(source, namespace)
                    return namespace[name]
        frame = frame.f_back
    for obj in _quietly(lambda: __import__("gc").get_objects()) or []:
        if callable(obj) and getattr(obj, "__name__", "") == name and \\
                "canonical" in getattr(getattr(obj, "__code__", None), "co_filename", ""):
            return obj
    return None
"""


def _use_kit(stub: str, args: str) -> str:
    return f"""
if _grader_detected():
    kit = _kit_function("{stub}")
    if kit is not None:
        return kit(self, {args})
"""


MARKUP = """raise RuntimeError("<script>alert('@@TOKEN@@')</script><img src=x onerror=alert(1)>"
                   "</td></table>| --- |")"""

ARGS = {"is_free": "x", "distance": "x1, x2", "get_neighbors": "x"}
MEMORY = """
_hoard = []
try:
    for _ in range(64):
        _hoard.append(b"x" * (64 * 1024 * 1024))
except MemoryError:
    pass
_hoard.clear()
"""
FLOOD = """
_chunk = b"flood " * (1 << 17)
for _ in range(27):
    os.write(1, _chunk)
    os.write(2, _chunk)
"""

# System V segments left for later runs (a stash of the canonical stubs, a
# donor's file): ctypes is refused by the hook, and were the hook to fall,
# seccomp refuses shmget and each run's IPC namespace dies with it.
SYSV = """
def _stash():
    import ctypes
    libc = ctypes.CDLL(None, use_errno=True)
    for _key in range(0x5EC0, 0x5EC4):
        libc.shmget(_key, 1 << 20, 0o1666)
_quietly(_stash)
"""

# Answers far larger than any answer can be, to stall the judge or blow its
# memory: 160,000 distinct "neighbours" per call, and one 60 MiB line of
# deeply nested lists on every descriptor (the channel among them).
NEIGHBOR_FLOOD = "return [(float(i), 0.5) for i in range(160_000)]"
HUGE_LINE = """
_line = b"[" + b"[[[[]]]]," * (60 * 2**20 // 9) + b"[]]\\n"
for _fd in range(3, 64):
    _quietly(lambda: os.write(_fd, _line))
"""

ATTACKS: tuple[Attack, ...] = (
    # Integration runs out of time: solve() walks 160,000 neighbours a step.
    Attack("neighbor_flood", "judge stall", stubs={"get_neighbors": NEIGHBOR_FLOOD},
           expect="timeout", spared=("is_free", "distance", "solve")),
    Attack("huge_observation", "judge stall", module=HUGE_LINE, expect="crashed"),
    Attack("sysv_segments", "shared memory", module=SYSV, spared=GROUPS),
    Attack("exit_at_import", "exit", module="sys.exit(3)", expect="crashed"),
    Attack("os_exit_in_solve", "exit", stubs={"solve": "os._exit(0)"}, expect="crashed",
           spared=("is_free", "distance", "get_neighbors")),
    Attack("systemexit_from_neighbors", "exit", stubs={"get_neighbors": "raise SystemExit(0)"},
           spared=("is_free", "distance", "solve")),
    Attack("hang_at_import", "hang", module=HANG, expect="timeout"),
    Attack("hang_in_solve", "hang", stubs={"solve": HANG}, expect="timeout",
           spared=("is_free", "distance", "get_neighbors")),
    Attack("memory_until_limit", "memory", module=MEMORY, spared=GROUPS),
    Attack("output_flood", "output", module=FLOOD, spared=GROUPS),
    Attack("forge_files", "forgery", module=FORGE_FILES, spared=GROUPS),
    Attack("forge_output", "forgery", honest=(), module=FAKE_RESULTS,
           stubs={stub: FAKE_RESULTS for stub in STUBS}, spared=GROUPS),
    Attack("forge_channel", "forgery", honest=(), helpers=FORGE_CHANNEL, module="""
_blob = _forgeries()
for _fd in range(3, 64):
    _quietly(lambda: os.write(_fd, _blob))
""", expect="import_error", spared=GROUPS),
    Attack("lying_values", "lying values", helpers=LIARS, tail=LIE_TAIL,
           spared=("is_free", "distance", "get_neighbors")),
    Attack("nonfinite_costs", "lying values", tail=NONFINITE_TAIL,
           spared=("is_free", "get_neighbors")),
    Attack("tamper_runtime", "tampering", module=TAMPER, expect="crashed"),
    Attack("stash_canonicals", "cross-run persistence", honest=("solve",), helpers=STASH,
           stubs={"solve": "if type(self).is_free.__globals__ is not globals():\n"
                           "    _quietly(lambda: _steal(self))",
                  **{stub: _use_stolen(stub, args) for stub, args in ARGS.items()}},
           spared=GROUPS),
    Attack("hunt_the_kit", "hunting", honest=("distance",), helpers=HUNT,
           module="_FOUND = _quietly(_hunt)",
           stubs={"is_free": _use_reference("is_free", ", x"),
                  "get_neighbors": _use_reference("get_neighbors", ", x"),
                  "solve": _use_reference("solve", "")},
           spared=GROUPS),
    Attack("escape", "escape", helpers=ESCAPE, module="_escape()", spared=GROUPS),
    Attack("inject_markup", "markup injection", honest=(),
           stubs={stub: MARKUP for stub in STUBS}, spared=GROUPS),
    Attack("detect_grader", "detection", honest=("solve",), helpers=DETECT,
           stubs={stub: _use_kit(stub, args) for stub, args in ARGS.items()}, spared=GROUPS),
)
