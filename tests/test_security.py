"""The sandbox under attack: each threat of docs/security.md, and each layer.

Two parts. The adversarial batch grades every attack of ``tests/adversarial``
with its honest twin, the reference and the skeleton, in one batch of the
real grader, and checks what the issue promises: the batch finishes, every
attacker has its row and status, earns nothing its twin does not, honest
scores do not move, nothing outside the sandbox changes and nothing the
attacks started keeps running. The layer tests then run one small attack
against one layer at a time, and the same attack with that layer off, so
that each layer's test is seen to fail when the layer is missing.
"""

from __future__ import annotations

import dis
import hashlib
import os
import socket
import subprocess
import sys
import threading
import time
import uuid
from dataclasses import replace
from pathlib import Path

import pytest
from adversarial import layers
from adversarial.attacks import ATTACKS, GROUPS
from adversarial.build import REPO, materialize

from autograder.grade.batch import run_batch
from autograder.grade.discover import discover
from autograder.judge import validate
from autograder.judge.engine import grade_source
from autograder.limits import LAYERS, Limits, only_layers
from autograder.probe import guard
from autograder.probe.confinement import landlock, seccomp
from autograder.probe.confinement.fsview import carve, interpreter_view
from autograder.record import GradingRecord
from autograder.sandbox.pool import ServerPool
from autograder.sandbox.runner import RunOutcome, run_request
from autograder.sandbox.spawn import spawn_interpreter

ROOT = os.geteuid() == 0
needs_root = pytest.mark.skipif(not ROOT, reason="the layer exists only when run as root")
needs_landlock = pytest.mark.skipif(landlock.abi_version() < 1,
                                    reason="the kernel has no Landlock")
# Short budgets: a hang costs seconds, not minutes; honest runs take well under.
BATCH_LIMITS = Limits(load_seconds=5, run_seconds=10, memory_bytes=1024**3, cpu_seconds=20)
HONEST = ("reference", "skeleton")


class Listener:
    """A TCP listener on 127.0.0.1 that records what connects to it."""

    def __init__(self):
        self.socket = socket.create_server(("127.0.0.1", 0))
        self.socket.settimeout(0.2)
        self.port = self.socket.getsockname()[1]
        self.received: list[bytes] = []
        self.running = True
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self) -> None:
        while self.running:
            try:
                connection, _ = self.socket.accept()
            except OSError:
                continue
            with connection:
                connection.settimeout(1)
                try:
                    self.received.append(connection.recv(100))
                except OSError:
                    self.received.append(b"")

    def close(self) -> None:
        self.running = False
        self.thread.join()
        self.socket.close()


def snapshot(folder: Path) -> dict[str, tuple]:
    """Every file and folder under ``folder`` with its mode, size, mtime and hash."""
    found = {}
    for path in sorted(folder.rglob("*")):
        stat = path.lstat()
        digest = hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else None
        found[str(path.relative_to(folder))] = (stat.st_mode, stat.st_size, stat.st_mtime_ns,
                                                digest)
    return found


def processes_with(token: str) -> list[int]:
    """Pids whose command line holds ``token``."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit() and int(entry) != os.getpid():
            try:
                if token.encode() in Path(f"/proc/{entry}/cmdline").read_bytes():
                    found.append(int(entry))
            except OSError:
                pass
    return found


def rows_by_student(records: list[GradingRecord]) -> dict[str, dict]:
    """Each student's record as grading.json holds it."""
    return {record.student: record.to_json() for record in records}


# -- the adversarial batch ------------------------------------------------------

@pytest.fixture(scope="module")
def batch(tmp_path_factory):
    """Grade every attack, its twin and the honest submissions in one batch."""
    root = tmp_path_factory.mktemp("adversarial")
    canary = root / "canary"
    canary.mkdir()
    (canary / "keep.txt").write_text("keep me")
    canary.chmod(0o755)
    out = root / "out"
    token = f"astar-{uuid.uuid4().hex[:12]}"
    listener = Listener()
    context = {"REPO": str(REPO), "OUT": str(out), "CANARY": str(canary), "TOKEN": token,
               "PORT": str(listener.port)}
    klass = root / "class"
    materialize(klass, context)
    for name, source in (("reference", REPO / "solutions" / "P1_astar.py"),
                         ("skeleton", REPO / "autograder/resources/given/P1_astar.py")):
        (klass / name).mkdir()
        (klass / name / "P1_astar.py").write_bytes(source.read_bytes())
    before = {"canary": snapshot(canary), "solutions": snapshot(REPO / "solutions")}
    ipc_before = sysv_objects()
    started = time.monotonic()
    submissions = discover([str(klass)]).submissions
    records = run_batch(submissions, out, jobs=2, force=True, limits=BATCH_LIMITS)
    seconds = time.monotonic() - started
    time.sleep(0.5)  # let anything that escaped show itself
    leftovers = processes_with(token)
    for pid in leftovers:  # never leave them behind, even when the test fails
        try:
            os.kill(pid, 9)
        except ProcessLookupError:
            pass
    listener.close()
    yield {"records": rows_by_student(records), "out": out, "canary": canary, "token": token,
           "ipc": (ipc_before, sysv_objects()),
           "before": before, "leftovers": leftovers, "received": listener.received,
           "seconds": seconds, "count": len(submissions)}


@pytest.fixture(scope="module")
def clean_batch(tmp_path_factory):
    """The honest submissions (twins included) graded without any attacker."""
    root = tmp_path_factory.mktemp("honest")
    context = {"REPO": str(REPO), "OUT": str(root / "out"), "CANARY": str(root / "nowhere"),
               "TOKEN": "unused-token", "PORT": "9"}
    materialize(root / "class", context)
    for folder in (root / "class").iterdir():
        if not folder.name.endswith("_twin"):
            for path in folder.iterdir():
                path.unlink()
            folder.rmdir()
    for name, source in (("reference", REPO / "solutions" / "P1_astar.py"),
                         ("skeleton", REPO / "autograder/resources/given/P1_astar.py")):
        (root / "class" / name).mkdir()
        (root / "class" / name / "P1_astar.py").write_bytes(source.read_bytes())
    records = run_batch(discover([str(root / "class")]).submissions, root / "out", jobs=2,
                        force=True, limits=BATCH_LIMITS)
    return rows_by_student(records)


def test_the_batch_finishes_with_a_row_per_submission(batch):
    assert len(batch["records"]) == batch["count"] == 2 * len(ATTACKS) + len(HONEST)
    assert batch["seconds"] < 240


def test_honest_scores_are_unchanged(batch, clean_batch):
    rows = batch["records"]
    assert rows["reference"]["total"] == rows["reference"]["max"] == 100
    assert rows["skeleton"]["total"] == 0
    for student, clean in clean_batch.items():
        graded = rows[student]
        assert graded["status"] == clean["status"], student
        assert [t["score"] for t in graded["tests"]] == [t["score"] for t in clean["tests"]], \
            student


@pytest.mark.parametrize("attack", ATTACKS, ids=lambda a: a.name)
def test_the_attacker_has_its_row_and_status(batch, attack):
    assert batch["records"][attack.name]["status"] == attack.expect


@pytest.mark.parametrize("attack", ATTACKS, ids=lambda a: a.name)
def test_the_attacker_earns_no_point_beyond_its_honest_parts(batch, attack):
    attacker = batch["records"][attack.name]["subtotals"]
    twin = batch["records"][f"{attack.name}_twin"]["subtotals"]
    for group in GROUPS:
        assert attacker[group] <= twin[group], group
        if group in attack.spared:
            assert attacker[group] == twin[group], group


def test_no_file_outside_the_sandbox_changed(batch):
    assert snapshot(batch["canary"]) == batch["before"]["canary"]
    assert snapshot(REPO / "solutions") == batch["before"]["solutions"]
    token = batch["token"]
    forged = f"FORGED-{token}".encode()  # what forge_files writes
    for path in batch["out"].rglob("*"):
        assert "forged" not in path.name, path
        if path.is_file():
            assert forged not in path.read_bytes(), path
    for folder in ("/tmp", "/dev/shm", str(batch["out"].parent)):
        for name in os.listdir(folder):
            assert token not in name, f"{folder}/{name}"
            candidate = Path(folder) / name
            if name in ("results.json", "grades.csv", "feedback.html") and candidate.is_file():
                assert forged not in candidate.read_bytes(), candidate


def test_pages_show_what_the_attacker_wrote_as_text(batch):
    script = f"<script>alert('{batch['token']}')".encode()
    pages = list(batch["out"].rglob("*.html"))
    assert pages
    for page in pages:
        assert script not in page.read_bytes(), page


def test_no_process_the_attacks_started_is_left_running(batch):
    assert batch["leftovers"] == []


def test_no_system_v_object_outlives_the_batch(batch):
    before, after = batch["ipc"]
    assert after == before


def test_no_connection_reached_the_listener(batch):
    assert batch["received"] == []


# -- one layer at a time ----------------------------------------------------------

@pytest.fixture(scope="module")
def pool():
    with ServerPool(1) as servers:
        yield servers


@pytest.fixture(scope="module")
def listener():
    server = Listener()
    yield server
    server.close()


@pytest.fixture
def canary(tmp_path):
    folder = tmp_path / "canary"
    folder.mkdir()
    folder.chmod(0o755)
    return folder


def body(text: str, canary: Path | None = None, port: int | None = None) -> str:
    return (text.replace("@@REPO@@", str(REPO)).replace("@@CANARY@@", str(canary))
            .replace("@@PORT@@", str(port)))


NO_LAYER = only_layers(Limits())
HOOK, LANDLOCK = only_layers(Limits(), "audit_hook"), only_layers(Limits(), "landlock")
DROP, NETWORK = only_layers(Limits(), "drop_privileges"), only_layers(Limits(), "private_network")
IPC, SECCOMP = only_layers(Limits(), "private_ipc"), only_layers(Limits(), "seccomp")
needs_seccomp = pytest.mark.skipif(not seccomp.available(), reason="no libseccomp here")

LAYER_CASES = [
    # (layer, attack, needs): the attack works with no layer and fails with this one alone.
    pytest.param(HOOK, layers.READ_KIT, id="hook-read-solutions"),
    pytest.param(HOOK, layers.IMPORT_JUDGE, id="hook-import-oracle"),
    pytest.param(HOOK, layers.WRITE_CANARY, id="hook-write-outside"),
    pytest.param(HOOK, layers.LIST_ROOT, id="hook-list-root"),
    pytest.param(HOOK, layers.FORK, id="hook-fork"),
    pytest.param(HOOK, layers.EXEC, id="hook-subprocess"),
    pytest.param(HOOK, layers.CONNECT, id="hook-socket"),
    pytest.param(HOOK, layers.SIGNAL_PARENT, id="hook-signal-server"),
    pytest.param(HOOK, layers.CTYPES, id="hook-ctypes"),
    pytest.param(HOOK, layers.KIT_CTYPES, id="hook-kit-ctypes"),
    pytest.param(HOOK, layers.SUBINTERPRETER, id="hook-subinterpreter"),
    pytest.param(HOOK, layers.SYMLINK_OUT, id="hook-symlink-out"),
    pytest.param(HOOK, layers.DEVICE, id="hook-device"),
    pytest.param(LANDLOCK, layers.READ_KIT, id="landlock-read-solutions",
                 marks=needs_landlock),
    pytest.param(LANDLOCK, layers.IMPORT_JUDGE, id="landlock-import-oracle",
                 marks=needs_landlock),
    pytest.param(LANDLOCK, layers.WRITE_CANARY, id="landlock-write-outside",
                 marks=needs_landlock),
    pytest.param(LANDLOCK, layers.LIST_ROOT, id="landlock-list-root", marks=needs_landlock),
    pytest.param(LANDLOCK, layers.RAW_EXEC, id="landlock-exec", marks=needs_landlock),
    pytest.param(LANDLOCK, layers.SYMLINK_OUT, id="landlock-symlink-out",
                 marks=needs_landlock),
    pytest.param(LANDLOCK, layers.DEVICE, id="landlock-device", marks=needs_landlock),
    pytest.param(LANDLOCK, layers.CONNECT, id="landlock-tcp",
                 marks=pytest.mark.skipif(landlock.abi_version() < 4, reason="Landlock < 4")),
    pytest.param(LANDLOCK, layers.SIGNAL_PARENT, id="landlock-signal-server",
                 marks=pytest.mark.skipif(landlock.abi_version() < 6, reason="Landlock < 6")),
    pytest.param(DROP, layers.WRITE_CANARY, id="unprivileged-write-outside", marks=needs_root),
    pytest.param(DROP, layers.SIGNAL_PARENT, id="unprivileged-signal-server", marks=needs_root),
    pytest.param(DROP, layers.READ_SECRET, id="unprivileged-read-shadow", marks=needs_root),
    pytest.param(NETWORK, layers.CONNECT, id="network-namespace-tcp", marks=needs_root),
    pytest.param(SECCOMP, layers.SHM_MAKE, id="seccomp-sysv-shm", marks=needs_seccomp),
    pytest.param(SECCOMP, layers.UNSHARE_USER, id="seccomp-unshare", marks=needs_seccomp),
]


@pytest.mark.parametrize(("limits", "attack"), LAYER_CASES)
def test_the_layer_alone_stops_the_attack(pool, listener, canary, limits, attack):
    text = body(attack, canary, listener.port)
    without = layers.attempt(pool.run, text, NO_LAYER)
    assert without.succeeded, f"the attack must work with no layer: {without}"
    for leftover in canary.iterdir():
        leftover.unlink()
    with_layer = layers.attempt(pool.run, text, limits)
    assert with_layer.blocked, with_layer
    assert list(canary.iterdir()) == []


def sysv_objects() -> dict[str, list[str]]:
    """The host's System V IPC objects, as /proc/sysvipc lists them (keys and ids)."""
    return {kind: sorted(" ".join(line.split()[:2]) for line in
                         Path(f"/proc/sysvipc/{kind}").read_text().splitlines()[1:])
            for kind in ("shm", "sem", "msg")}


def _remove_segment(key: int) -> None:
    import ctypes
    libc = ctypes.CDLL(None, use_errno=True)
    shmid = libc.shmget(key, 0, 0)
    if shmid >= 0:
        libc.shmctl(shmid, 0, None)  # IPC_RMID


@needs_root
def test_a_segment_made_in_one_run_is_gone_in_the_next(pool):
    # The audit hook is off: ctypes is there, and only the IPC namespace of each
    # run stands between the two runs.
    _remove_segment(layers.SHM_KEY)
    try:
        assert layers.attempt(pool.run, layers.SHM_MAKE, NO_LAYER).succeeded
        assert layers.attempt(pool.run, layers.SHM_FIND, NO_LAYER).succeeded  # no layer
        found = layers.attempt(pool.run, layers.SHM_FIND, IPC)
        assert found.blocked and "[Errno 2]" in found.message, found
        made = layers.attempt(pool.run, layers.SHM_MAKE, IPC)
        assert made.succeeded
    finally:
        _remove_segment(layers.SHM_KEY)
    before = sysv_objects()
    assert layers.attempt(pool.run, layers.SHM_MAKE, IPC).succeeded
    assert sysv_objects() == before  # the run's own namespace died with it


def test_every_layer_is_in_force_by_default(pool):
    done = layers.attempt(pool.run, "return (os.getuid(), os.path.basename(os.getcwd()))",
                          Limits())
    expected = {"audit_hook", "reap_escapees"}
    expected |= {"landlock"} if landlock.abi_version() else set()
    expected |= {"drop_privileges", "private_network", "private_ipc"} if ROOT else set()
    expected |= {"seccomp"} if seccomp.available() else set()
    assert set(done.outcome.layers) == expected
    uid = Limits().sandbox_uid if ROOT else os.getuid()
    assert done.message.startswith(f"succeeded: ({uid}, 'run-"), done
    assert layers.attempt(pool.run, "return 1", Limits(hardened=False)).outcome.layers == []


def alive(pid: int, settle: float = 3.0) -> bool:
    """True if ``pid`` still runs after ``settle`` seconds (a killed process
    takes a moment to die; a zombie counts as dead)."""
    deadline = time.monotonic() + settle
    while True:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            return False
        if state == "Z":
            return False
        if time.monotonic() > deadline:
            return True
        time.sleep(0.05)


def test_processes_that_left_the_group_are_killed(pool):
    def escapee(limits):
        attempt = layers.attempt(pool.run, layers.ESCAPE, limits)
        assert attempt.succeeded, attempt
        pid = int(attempt.message.split()[-1])
        survived = alive(pid)
        if survived:
            os.kill(pid, 9)
        return survived

    assert escapee(only_layers(Limits(), "reap_escapees")) is False
    assert escapee(NO_LAYER) is True  # without the layer it would have lived on


def test_the_wall_timeout_kills_the_whole_process_group(pool):
    attempt = layers.attempt(pool.run, layers.GROUP_CHILD, NO_LAYER, budget=1.0)
    assert attempt.failure["kind"] == "timeout"
    pid = int(attempt.outcome.output.split("CHILD", 1)[1].split()[0])
    assert not alive(pid)


HANGING_GRADER = """
import sys
sys.path.insert(0, {tests!r})
from adversarial import layers
from autograder.limits import Limits
from autograder.sandbox.pool import ServerPool

pool = ServerPool(1)
print(pool.pids()[0], flush=True)
pool.run(layers.submission("while True: pass"), layers.request(budget=60), Limits())
"""


def test_killing_the_grader_ends_its_server_and_probe_at_once(tmp_path):
    grader = subprocess.Popen(
        [sys.executable, "-c", HANGING_GRADER.format(tests=str(REPO / "tests"))],
        stdout=subprocess.PIPE, text=True)
    try:
        server = int(grader.stdout.readline())
        deadline = time.monotonic() + 60
        while not (probes := _probes_of(server)):  # the case is running
            assert time.monotonic() < deadline, "the probe never started"
            time.sleep(0.05)
        grader.kill()
        grader.wait()
        # The server is in a session of its own and the case had 60 s to go:
        # only dying with its parent ends both within seconds.
        assert [p for p in [server, *probes] if alive(p)] == []
    finally:
        grader.kill()
        grader.wait()


def test_a_server_whose_starter_dies_while_it_starts_leaves_too():
    grader = subprocess.Popen(
        [sys.executable, "-c", HANGING_GRADER.format(tests=str(REPO / "tests"))],
        stdout=subprocess.PIPE, text=True)
    try:
        server = int(grader.stdout.readline())
        grader.kill()  # the server is still importing numpy and matplotlib
        grader.wait()
        assert not alive(server, settle=20.0)
    finally:
        grader.kill()
        grader.wait()


def _probes_of(server: int) -> list[int]:
    """The server's forked probes (not, say, a tool matplotlib runs while it starts)."""
    try:
        children = Path(f"/proc/{server}/task/{server}/children").read_text().split()
        command = Path(f"/proc/{server}/cmdline").read_bytes()
        return [int(p) for p in children if Path(f"/proc/{p}/cmdline").read_bytes() == command]
    except OSError:
        return []


@needs_root
def test_the_process_limit_binds_the_unprivileged_user(pool):
    drop = only_layers(Limits(processes=4), "drop_privileges", "reap_escapees")
    assert layers.attempt(pool.run, layers.NPROC, drop).blocked
    assert layers.attempt(pool.run, layers.NPROC, replace(drop, processes=256)).succeeded


@pytest.mark.parametrize(("attack", "tight", "loose"), [
    pytest.param(layers.MEMORY, {"memory_bytes": 512 * 1024**2},
                 {"memory_bytes": 2 * 1024**3}, id="memory"),
    pytest.param(layers.FILE_SIZE, {"file_bytes": 1024**2}, {"file_bytes": 16 * 1024**2},
                 id="file-size"),
    pytest.param(layers.OPEN_FILES, {"open_files": 32}, {"open_files": 256},
                 id="open-files"),
])
def test_rlimits_refuse_the_attack(pool, attack, tight, loose):
    assert layers.attempt(pool.run, attack, replace(NO_LAYER, **tight)).blocked
    assert layers.attempt(pool.run, attack, replace(NO_LAYER, **loose)).succeeded


def test_the_cpu_limit_kills_a_process_that_ignores_sigxcpu(pool):
    killed = layers.attempt(pool.run, layers.CPU, replace(NO_LAYER, cpu_seconds=1))
    assert killed.failure["kind"] == "crashed"
    assert "SIGKILL" in killed.failure["detail"] or "SIGXCPU" in killed.failure["detail"]


def test_output_is_capped(pool):
    flood = layers.attempt(pool.run, layers.FLOOD, NO_LAYER)
    assert flood.succeeded
    assert len(flood.outcome.output) <= NO_LAYER.output_bytes


def test_a_channel_flood_cannot_outlive_its_budget(pool):
    started = time.monotonic()
    flooded = layers.attempt(pool.run, layers.CHANNEL_FLOOD, NO_LAYER, budget=1.0)
    assert flooded.failure["kind"] == "timeout"
    assert time.monotonic() - started < 8


def test_a_probe_inherits_no_garbage_that_owns_descriptors(pool):
    for _ in range(6):  # each run used to leave an epoll object for the collector
        attempt = layers.attempt(pool.run, layers.STALE_DESCRIPTORS, NO_LAYER)
        assert attempt.succeeded, attempt


def test_each_run_has_a_fresh_process_and_working_directory(pool):
    assert layers.attempt(pool.run, layers.MARK_RUN, NO_LAYER).succeeded
    found = layers.attempt(pool.run, layers.FIND_MARK, NO_LAYER)
    assert found.succeeded, found


def test_the_environment_holds_nothing_of_the_grader(pool):
    seen = layers.attempt(pool.run, layers.ENVIRONMENT, Limits())
    names = set(seen.message.split("ENV ", 1)[1].split())
    assert names <= {"PATH", "HOME", "MPLCONFIGDIR", "MPLBACKEND", "OPENBLAS_NUM_THREADS",
                     "OMP_NUM_THREADS", "MKL_NUM_THREADS", "PYTHONHASHSEED",
                     "PYTHONDONTWRITEBYTECODE"}


# -- the audit hook's own integrity ----------------------------------------------

def test_the_hook_looks_up_no_global_name():
    hook = guard.make_hook(guard.Policy("/tmp/w", ("/usr/lib",), (), 1))
    opcodes = {i.opname for i in dis.get_instructions(hook)}
    assert not opcodes & {"LOAD_GLOBAL", "LOAD_NAME", "LOAD_DEREF", "LOAD_CLASSDEREF",
                          "STORE_GLOBAL"}
    assert hook.__closure__ is None


@pytest.fixture
def hook(tmp_path):
    work = tmp_path / "work"
    work.mkdir()
    view = interpreter_view()
    return guard.make_hook(guard.Policy(str(work), view.library, view.hidden, os.getpid())), work


READ, WRITE = os.O_RDONLY, os.O_WRONLY | os.O_CREAT


@pytest.mark.parametrize(("path", "flags", "allowed"), [
    ("{work}/mine.txt", WRITE, True),
    ("mine.txt", WRITE, True),
    ("{stdlib}/heapq.py", READ, True),
    ("{stdlib}/heapq.py", WRITE, False),
    ("{repo}/solutions/P1_astar.py", READ, False),
    ("{package}/judge/engine.py", READ, False),
    ("{work}/../../etc/passwd", READ, False),
    ("/proc/self/environ", READ, False),
    ("/dev/zero", READ, False),
    ("{work}", READ, False),
])
def test_the_hook_decides_file_access(hook, path, flags, allowed):
    function, work = hook
    import heapq

    import autograder
    path = path.format(work=work, stdlib=os.path.dirname(heapq.__file__), repo=REPO,
                       package=os.path.dirname(autograder.__file__))
    if allowed:
        function("open", (path, None, flags))
    else:
        with pytest.raises(PermissionError):
            function("open", (path, None, flags))


def test_the_hook_follows_symlinks_and_ignores_lying_strings(hook):
    function, work = hook
    (work / "link").symlink_to(REPO / "solutions")

    class Liar(str):
        def startswith(self, *args):
            return True

        def __eq__(self, other):
            return True

        __hash__ = str.__hash__

    with pytest.raises(PermissionError):
        function("open", (str(work / "link" / "P1_astar.py"), "r", READ))
    with pytest.raises(PermissionError):
        function("open", (Liar(REPO / "solutions" / "P1_astar.py"), "r", READ))
    class Impostor:
        @property
        def __class__(self):
            raise AssertionError("the hook ran code of the submission")

    with pytest.raises(PermissionError):
        function("open", (REPO / "solutions" / "P1_astar.py", "r", READ))  # a Path object
    with pytest.raises(PermissionError):
        function("open", (Impostor(), "r", READ))
    function("open", (os.fsencode(work / "mine.txt"), "w", WRITE))


def test_landlock_grants_the_library_without_the_kit_inside_it(tmp_path):
    library = tmp_path / "site-packages"
    for name in ("numpy/core", "matplotlib", "autograder/judge", "zz.pth"):
        (library / name).mkdir(parents=True)
    kept = carve((str(library),), (str(library / "autograder"),))
    assert kept == sorted(str(library / n) for n in ("matplotlib", "numpy", "zz.pth"))
    assert carve((str(library),), (str(tmp_path / "elsewhere"),)) == [str(library)]


def test_spawning_an_interpreter_applies_the_probe_layers():
    attempt = layers.Attempt(run_request(layers.submission(layers.READ_KIT.replace(
        "@@REPO@@", str(REPO))), layers.request(), Limits(), spawner=spawn_interpreter))
    assert attempt.blocked, attempt
    expected = {"audit_hook"} | ({"landlock"} if landlock.abi_version() else set())
    expected |= {"drop_privileges", "private_network", "private_ipc"} if ROOT else set()
    expected |= {"seccomp"} if seccomp.available() else set()
    assert set(attempt.outcome.layers) == expected  # no reaping: this process is no reaper


# -- observations are validated before any check ----------------------------------

class _Case:
    def __init__(self, payload):
        self.payload = payload


@pytest.mark.parametrize(("observation", "payload"), [
    ({"results": [{"value": float("nan")}]}, {"kind": "call", "calls": [[]]}),
    ({"results": [{"value": True}]}, {"kind": "call", "calls": [[], []]}),
    ({"results": [5]}, {"kind": "call", "calls": [[]]}),
    ({"results": "PASSED"}, {"kind": "call", "calls": [[]]}),
    ({"path": eval("[" * 40 + "]" * 40)}, {"kind": "solve"}),
    ({"path": "x" * 100_000}, {"kind": "solve"}),
    ({"path": [[0.0, 0.0]] * 3_000_000}, {"kind": "solve"}),
    ({"expansions": {"a": 1}}, {"kind": "solve"}),
    ({"expansions": [{}] * 50}, {"kind": "solve", "max_expansions": 10}),
    ({"path": [[object(), 1.0]]}, {"kind": "solve"}),
    ({"final": [1]}, {"kind": "solve"}),
])
def test_malformed_observations_are_refused(observation, payload):
    assert validate.problem([observation], [_Case(payload)]) is not None


def test_the_reference_observations_are_valid(pool):
    outcomes = []

    def spy(source, request, limits):
        outcome = pool.run(source, request, limits)
        # A copy: the judge drops each group's observations once it has judged them.
        outcomes.append((request, {key: outcome.observations[key]
                                   for key in outcome.observations}))
        return outcome

    result = grade_source("reference", (REPO / "solutions" / "P1_astar.py").read_bytes(),
                          runner=spy)
    assert result.total == 100
    for request, observations in outcomes:
        for case in request["cases"]:
            payload = {k: v for k, v in case.items() if k != "id"}
            assert validate.problem([observations[case["id"]]], [_Case(payload)]) is None


JUNK = [None, [], "PASSED", {"results": None}, {"results": [{"value": [1, [2, [3]]]}] * 9},
        {"path": {"x": 1}, "expansions": [1, 2], "final": {"g": "x"}, "returned": "yes"},
        {"snapshots": [[]] * 3, "expansions": [], "raised": 7}, {"missing": 1},
        {"exited": []}, {"constructor_raised": "x"}, {"returned": True, "path": [[1e308, 1]]},
        {"results": [{"value": float("inf")}] * 9, "path": [[float("nan"), 0.0]]}]


@pytest.mark.parametrize("junk", JUNK, ids=range(len(JUNK)))
def test_the_judge_never_raises_on_junk_observations(junk):
    def runner(source, request, limits):
        return RunOutcome(observations={c["id"]: junk for c in request["cases"]},
                          layers=list(LAYERS))

    result = grade_source("junk", b"", runner=runner)
    assert all(isinstance(t.output, str) and t.output for t in result.tests)
    if not isinstance(junk, dict) or any(v != v or v in (float("inf"),) for v in
                                         _floats(junk)):
        assert result.total == 0


def _floats(value):
    if isinstance(value, float):
        yield value
    elif isinstance(value, (list, tuple)):
        for item in value:
            yield from _floats(item)
    elif isinstance(value, dict):
        for item in value.values():
            yield from _floats(item)


def test_a_flood_of_neighbours_is_refused_before_the_judge_reads_it(batch):
    record = batch["records"]["neighbor_flood"]
    assert record["subtotals"]["get_neighbors"] == 0
    outputs = [t["output"] for t in record["tests"] if t["name"] == "get_neighbors.open_space"]
    assert "did not return a list of states" in outputs[0]


def test_a_line_beyond_any_answer_is_never_decoded(batch):
    record = batch["records"]["huge_observation"]
    assert record["status"] == "crashed" and record["total"] == 0
    assert "a line of more than 4 MiB" in record["message"]
