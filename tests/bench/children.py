"""The benchmark scripts' child processes (learners, actors): a script stopped with SIGINT or
SIGTERM passes SIGINT to every child still running (a learner then writes its final checkpoint
and the actors stop), kills those that have not exited after a grace period, and exits with
128 + the signal's number, so no process of a stopped benchmark keeps running."""
import signal
import subprocess
import sys
import time

_live = []


def track(p):
    """Registers a child (a subprocess.Popen) and returns it."""
    _live.append(p)
    return p


def stop_on_signals(who, grace_s=20.0):
    def handler(signum, _frame):
        running = [p for p in _live if p.poll() is None]
        print(f"{who}: {signal.Signals(signum).name}, stopping {len(running)} processes", file=sys.stderr)
        for p in running:
            p.send_signal(signal.SIGINT)
        deadline = time.time() + grace_s
        for p in running:
            try:
                p.wait(timeout=max(0.1, deadline - time.time()))
            except subprocess.TimeoutExpired:
                p.kill()
        sys.exit(128 + signum)

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)
