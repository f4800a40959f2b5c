"""The planner's own keeper: a time limit and a clean-up that outlive its caller.

``ExternalPlanner`` runs every planner through this script (standard library
only, started with ``python -S``, a few milliseconds)::

    python -S watchdog.py PARENT_PID LIMIT_S GRACE_S WORKDIR -- ARGV...

It leads the planner's process group (the caller starts it in a new session)
and runs ARGV in that group. While the caller lives, the caller enforces its
time limit as before (SIGTERM to the group, SIGKILL after the grace period);
the watchdog only passes the planner's exit status through: the same exit
code, or the same signal. When the caller dies (even by SIGKILL: then it can
clean nothing up itself), or when LIMIT_S passes, the watchdog stops the whole
group (SIGTERM, then SIGKILL after GRACE_S) and, the caller being gone,
removes WORKDIR. Fast Downward's driver and search used to run on under PID 1
for ~50 s after a killed planner interface, and leak their temporary directory.
"""
import os
import shutil
import signal
import subprocess
import sys
import time

#: Seconds between checks that the caller still lives (PR_SET_PDEATHSIG wakes at once where it works).
CHECK = 0.2


def _group_members(pgid):
    """The pids of the process group, the watchdog excepted."""
    pids = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit() or int(entry) == os.getpid():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":      # fields: state, ppid, pgrp, ...
            pids.append(int(entry))
    return pids


def _kill_members(pgid, sig):
    for pid in _group_members(pgid):
        try:
            os.kill(pid, sig)
        except OSError:
            pass


def _wait(child, timeout):
    """The child's wait status, or None if it still runs after ``timeout`` s."""
    deadline = time.monotonic() + timeout
    while True:
        pid, status = os.waitpid(child.pid, os.WNOHANG)
        if pid:
            return status
        left = deadline - time.monotonic()
        if left <= 0:
            return None
        signal.sigtimedwait([signal.SIGCHLD, signal.SIGUSR1], min(CHECK, left))


def _watch_parent(parent):
    """Ask the kernel for SIGUSR1 when the caller dies (Linux); polling getppid covers the rest."""
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGUSR1, 0, 0, 0)   # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
    return os.getppid() == parent


def main(argv):
    parent, limit, grace, workdir = int(argv[1]), float(argv[2]), float(argv[3]), argv[4]
    command = argv[argv.index("--") + 1:]
    if os.getpgrp() != os.getpid():
        os.setpgid(0, 0)    # lead a group of its own: the group it stops must hold the planner and nothing else
    # Signals the caller sends to the group are for the planner: a handler (not SIG_IGN,
    # which exec would pass on) keeps the watchdog alive to report the planner's status.
    signal.signal(signal.SIGTERM, lambda *_: None)
    signal.signal(signal.SIGINT, lambda *_: None)
    signal.pthread_sigmask(signal.SIG_BLOCK, [signal.SIGCHLD, signal.SIGUSR1])
    alive = _watch_parent(parent)
    try:
        child = subprocess.Popen(command, preexec_fn=lambda: signal.pthread_sigmask(
            signal.SIG_UNBLOCK, [signal.SIGCHLD, signal.SIGUSR1]))
    except OSError as err:
        print(f"watchdog: cannot run {command[0]}: {err}", file=sys.stderr)
        return 127
    deadline = time.monotonic() + limit
    status = None
    while alive and status is None and time.monotonic() < deadline:
        status = _wait(child, min(CHECK, max(0.0, deadline - time.monotonic())))
        alive = os.getppid() == parent
    if status is None:                      # the caller died, or the planner's own limit passed
        pgid = os.getpgrp()
        _kill_members(pgid, signal.SIGTERM)
        status = _wait(child, grace)
        _kill_members(pgid, signal.SIGKILL)
        if status is None:
            status = os.waitpid(child.pid, 0)[1]
        if not alive:
            shutil.rmtree(workdir, ignore_errors=True)
            return 1
    if os.WIFSIGNALED(status):
        sig = os.WTERMSIG(status)
        if sig != signal.SIGKILL:   # SIGKILL has no handler to reset
            signal.signal(sig, signal.SIG_DFL)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, [sig])
        os.kill(os.getpid(), sig)
    return os.WEXITSTATUS(status) if os.WIFEXITED(status) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
