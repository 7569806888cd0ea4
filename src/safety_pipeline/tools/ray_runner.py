"""run_scenarios on a Ray cluster: each mission one Ray task (docs/simulator.md: On a Ray cluster).

A task flies its mission exactly as a local run does (``run_scenarios.run_mission``: its own ROS
master and UDP ports, roslaunch in its own process group, the wall-clock limit) in a scratch
folder on its node, and returns the row, the node it ran on and, when the driver keeps the
runs' folders, that folder as a gzipped tar which the driver unpacks. A task whose worker dies
(its process killed, its node lost) is submitted once more, spread to another node where there
is one, and its row says so (``attempts``, ``lost``); a second loss is a failed row with the
reason, never a missing one. Ctrl-C cancels every task and waits for their missions to shut their
nodes down; the kernel sends a killed worker's
roslaunch SIGINT (``PR_SET_PDEATHSIG``), and roslaunch shuts its nodes down. A mission runs with the
CPU priority and thread settings of a local run, not those Ray gives its workers.

Every node needs the package set up at the same path as the driver (``make setup``) and its Ray
started from ``source scripts/env.sh`` (config/ray/cluster.yaml does both).
"""
import io
import math
import os
import shutil
import signal
import socket
import tarfile
import tempfile
from pathlib import Path

CONNECT_TIMEOUT_S = 30.0
RETRIES = 1  # resubmissions of a task whose worker died
CANCEL_GRACE_S = 45.0  # s Ctrl-C waits for the cancelled missions to shut their nodes down
# Ray's switch for clusters beyond one host; "0" binds every Ray process to the loopback.
LOOPBACK_ONLY = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"


class RayUnavailable(RuntimeError):
    """The Ray cluster cannot be reached or started; the message names the address and the cause."""


def connect(address, timeout=CONNECT_TIMEOUT_S):
    """``ray.init`` for ``local`` (a one-host cluster started here, on the loopback only),
    ``auto`` (the cluster the local host's ``ray start`` joined) or ``ray://host:port`` (Ray Client);
    raises RayUnavailable within ``timeout`` s when it cannot. Call it from the main thread (Ray's
    driver shuts its cluster down when started from another)."""
    if address == "local":
        os.environ[LOOPBACK_ONLY] = "0"  # read when ray is imported: every Ray process on 127.0.0.1
    import ray
    if address.startswith("ray://"):
        host, _, port = address[len("ray://"):].rpartition(":")
        try:
            socket.create_connection((host, int(port)), timeout=min(timeout, 10.0)).close()
        except (OSError, ValueError) as error:
            raise RayUnavailable(f"cannot reach the Ray cluster at {address!r}: {error} "
                                 "(start one with 'ray start --head --ray-client-server-port=10001')") from None

    def give_up(_signum, _frame):
        raise TimeoutError(f"no answer within {timeout:.0f} s")
    previous = signal.signal(signal.SIGALRM, give_up)
    signal.alarm(int(math.ceil(timeout)))
    try:
        if address == "local":
            ray.init(log_to_driver=False, include_dashboard=False)
        else:
            ray.init(address=address, log_to_driver=False)
    except Exception as error:  # ConnectionError, ValueError, TimeoutError: all mean unusable
        raise RayUnavailable(f"cannot reach the Ray cluster at {address!r}: {error} "
                             "(start one with 'ray start --head', or use --ray local)") from None
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    alive = [node for node in ray.nodes() if node["Alive"]]
    return f"{len(alive)} node(s), {ray.cluster_resources().get('CPU', 0):g} CPUs"


def _mission_process():
    """preexec_fn of a mission's roslaunch on a worker: SIGINT when the worker dies; SIGINT
    unblocked (a Ray worker blocks it, and the signal mask survives exec: every node would then wait
    out roslaunch's escalation to SIGTERM, 30 s and more, at the end of each mission); and the CPU
    priority of a local run (Ray starts its workers at niceness 15)."""
    import ctypes
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGINT)  # 1: PR_SET_PDEATHSIG
    try:
        os.setpriority(os.PRIO_PROCESS, 0, 0)
    except OSError:
        pass  # not allowed to raise the priority: the mission runs at the worker's


def _fly(run, name, real_time_factor, extra_args, keep):
    """The Ray task: one mission in a scratch folder; (row, node, tar.gz bytes or None)."""
    import ray
    from safety_pipeline.tools.run_scenarios import run_mission
    node = {"node_id": ray.get_runtime_context().get_node_id(), "host": socket.gethostname(), "pid": os.getpid()}
    os.environ.pop("OMP_NUM_THREADS", None)  # Ray's 1 for a task: the mission's nodes choose their own threads
    scratch = Path(tempfile.mkdtemp(prefix="ray_mission_"))
    try:
        row = run_mission(run, scratch / name, real_time_factor, extra_args, preexec_fn=_mission_process)
        archive = None
        if keep:
            buffer = io.BytesIO()
            with tarfile.open(fileobj=buffer, mode="w:gz") as tar:
                tar.add(scratch / name, arcname=name)
            archive = buffer.getvalue()
        return row, node, archive
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def run_all(runs, names, root, real_time_factor, extra_args, cpus_per_mission, keep, progress, failed_row):
    """Every run as a Ray task; rows in the order of ``runs``. ``failed_row(run, reason)`` makes the
    row of a mission lost twice."""
    import ray
    from ray.exceptions import RayError, RayTaskError
    task = ray.remote(num_cpus=cpus_per_mission, max_retries=0)(_fly)
    pending, lost, rows = {}, [[] for _ in runs], [None] * len(runs)

    def submit(i):
        options = {"scheduling_strategy": "SPREAD"} if lost[i] else {}
        pending[task.options(**options).remote(runs[i], names[i], real_time_factor, extra_args, keep)] = i

    for i in range(len(runs)):
        submit(i)
        progress.update(started=1)
    try:
        while pending:
            (ref,), _ = ray.wait(list(pending), num_returns=1)
            i = pending.pop(ref)
            node = None
            try:
                row, node, archive = ray.get(ref)
            except RayTaskError as error:  # the task's own code failed: a failed row, not a lost worker
                row, archive = failed_row(runs[i], f"runner error: {error.cause!r}"), None
            except RayError as error:      # the worker or its node died
                lost[i].append(f"{type(error).__name__}: {str(error).splitlines()[0]}")
                if len(lost[i]) <= RETRIES:
                    submit(i)
                    continue
                row, archive = failed_row(runs[i], f"worker lost {len(lost[i])} times: {lost[i][-1]}"), None
            if archive is not None:
                with tarfile.open(fileobj=io.BytesIO(archive), mode="r:gz") as tar:
                    tar.extractall(root)  # written by _fly: one folder, names[i]
                row["folder"] = str(Path(root) / names[i])
            row.update(executor="ray", node=node, attempts=len(lost[i]) + (node is not None), lost=lost[i])
            rows[i] = row
            progress.update(row=row)
    except KeyboardInterrupt:
        # Not force: the task is interrupted where it waits, and run_mission stops its roslaunch, which
        # shuts its nodes down (a killed worker leaves them to the kernel's SIGINT to roslaunch alone).
        for ref in pending:
            ray.cancel(ref, force=False)
        ray.wait(list(pending), num_returns=len(pending), timeout=CANCEL_GRACE_S)
        raise
    return rows
