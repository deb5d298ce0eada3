#!/usr/bin/env python3
"""Hosts made of Linux network namespaces, for the multi-host tests: real UDP between separate
network stacks on one machine, with no traffic leaving it.

Topology: one 'switch' namespace holding a bridge, and one namespace per host joined to it by a
veth pair (eth0 in the host, p-<host> on the bridge). The addresses (10.77.0.1, .2, ... /24) exist
only inside these namespaces, so parallel clusters (one switch each) never see each other, and the
machine's own interfaces and routes are untouched. Cutting a host's link sets its bridge port down
(the host keeps its address and sees NO-CARRIER, as with an unplugged cable).

Optionally each host runs its own sshd (Debian's openssh-server, `sshd -f` with a config in the
cluster's temp dir, a throwaway host key, root login with a throwaway test key only), so scripts go
through a real ssh path: `ip netns exec <ns of A> ssh -F <dir>/ssh_config <address of B> CMD`.
Nothing of the system's ssh configuration is read or changed (the client uses -F; sshd uses -f;
only /run/sshd, sshd's compiled-in privilege separation directory, is created when missing, as the
ssh service does).

As a library (what the Python tests use):
    with Cluster(["a", "b", "c"], sshd=True) as c:    # Cluster.check() first: None or why not
        c.popen("a", [...]); c.addr("b"); c.link("b", up=False); c.ssh_argv("a", "b", "hostname")
Teardown (leaving the with block, an exception, interpreter exit, SIGTERM/SIGINT/SIGHUP) kills what runs in the namespaces and
deletes them; namespaces a killed test left behind (named sscmh<pid>-..., pid dead) are deleted by
the next cluster that starts. Every command (sshd, and so what runs over ssh) also gets its own
UTS namespace with the host's name as hostname.

As a command (what shell scripts use; the state is a JSON file):
    netns.py check                                   exit 0, or 77 with the reason on stderr
    netns.py up STATE --hosts a,b,c [--sshd]         builds it, writes STATE (JSON, below), prints it
    netns.py down STATE                              tears it down (idempotent; use it in a trap)
    netns.py link STATE HOST up|down
    netns.py exec STATE HOST -- CMD ...
STATE: {"prefix", "dir", "hosts": {name: {"ns", "addr"}}, "hosts_file", "ssh_config", "ssh_key",
"sshd": bool}; hosts_file lists every address, one per line (transport.hosts_file).
"""
import atexit
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

SKIP = 77  # CTest SKIP_RETURN_CODE of the multi-host tests
SUBNET = "10.77.0"
_STALE = re.compile(r"^sscmh(\d+)-")


def _ip(*args, check=True):
    r = subprocess.run(["ip", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if check and r.returncode != 0:
        raise RuntimeError(f"ip {' '.join(args)}: {r.stderr.strip()}")
    return r


def _namespaces():
    r = _ip("netns", "list", check=False)
    return [line.split()[0] for line in r.stdout.splitlines() if line.strip()]


def _pid_alive(pid):
    try:
        os.kill(pid, 0)
        return True
    except ProcessLookupError:
        return False
    except PermissionError:
        return True


def _kill_ns_processes(ns):
    r = _ip("netns", "pids", ns, check=False)
    pids = [int(p) for p in r.stdout.split() if p.isdigit()]
    for sig in (signal.SIGTERM, signal.SIGKILL):
        for p in pids:
            try:
                os.kill(p, sig)
            except ProcessLookupError:
                pass
        deadline = time.time() + 3
        while pids and time.time() < deadline:
            pids = [p for p in pids if _pid_alive(p)]
            time.sleep(0.05)
        if not pids:
            return


def _delete_ns(ns):
    _kill_ns_processes(ns)
    _ip("netns", "delete", ns, check=False)


def remove_stale():
    """Deletes the namespaces of clusters whose creating process is gone (a SIGKILLed test)."""
    for ns in _namespaces():
        m = _STALE.match(ns)
        if m and not _pid_alive(int(m.group(1))):
            _delete_ns(ns)


def check():
    """None when namespaces can be made here, else the reason (one line)."""
    if shutil.which("ip") is None:
        return "iproute2's ip is not installed"
    probe = f"sscmh{os.getpid()}-probe"
    r = _ip("netns", "add", probe, check=False)
    if r.returncode != 0:
        why = r.stderr.strip().splitlines()[-1] if r.stderr.strip() else "ip netns add failed"
        return f"cannot create network namespaces (needs root / CAP_NET_ADMIN, euid {os.geteuid()}): {why}"
    try:
        r = _ip("-n", probe, "link", "add", "t0", "type", "veth", "peer", "name", "t1", check=False)
        if r.returncode != 0:
            return f"cannot create veth pairs: {r.stderr.strip()}"
    finally:
        _ip("netns", "delete", probe, check=False)
    return None


def check_sshd():
    for exe in ("/usr/sbin/sshd", "ssh", "ssh-keygen"):
        if shutil.which(exe) is None:
            return f"{exe} not found (deploy/install_deps.sh installs openssh-server and openssh-client)"
    return None


class Cluster:
    def __init__(self, hosts, sshd=False, prefix=None, workdir=None):
        if len(hosts) < 1 or len(hosts) > 200 or len(set(hosts)) != len(hosts):
            raise ValueError(f"hosts must be 1..200 distinct names, got {hosts}")
        for h in hosts:
            if not re.fullmatch(r"[a-z][a-z0-9]{0,7}", h):
                raise ValueError(f"host name '{h}' must be [a-z][a-z0-9]{{0,7}} (it names an interface)")
        self.hosts = list(hosts)
        self.prefix = prefix or f"sscmh{os.getpid()}-"
        self.dir = workdir or tempfile.mkdtemp(prefix="ssc_netns_")
        self.want_sshd = sshd
        self.sshd = {}
        self.procs = []
        self._up = False
        self._old_handlers = {}

    # --- names --------------------------------------------------------------------------------
    def ns(self, host):
        return self.prefix + host

    @property
    def switch(self):
        return self.prefix + "sw"

    def addr(self, host):
        return f"{SUBNET}.{self.hosts.index(host) + 1}"

    @property
    def hosts_file(self):
        return os.path.join(self.dir, "hosts")

    @property
    def ssh_config(self):
        return os.path.join(self.dir, "ssh_config")

    @property
    def ssh_key(self):
        return os.path.join(self.dir, "id_test")

    # --- life cycle ---------------------------------------------------------------------------
    def __enter__(self):
        self.up()
        return self

    def __exit__(self, *exc):
        self.down()
        return False

    def up(self):
        remove_stale()
        atexit.register(self.down)
        for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
            self._old_handlers[sig] = signal.signal(sig, self._on_signal)
        self._up = True
        try:
            _ip("netns", "add", self.switch)
            _ip("-n", self.switch, "link", "add", "br0", "type", "bridge")
            _ip("-n", self.switch, "link", "set", "br0", "up")
            for h in self.hosts:
                ns = self.ns(h)
                _ip("netns", "add", ns)
                _ip("-n", ns, "link", "set", "lo", "up")
                _ip("-n", ns, "link", "add", "eth0", "type", "veth", "peer", "name", "p-" + h, "netns", self.switch)
                _ip("-n", ns, "addr", "add", f"{self.addr(h)}/24", "dev", "eth0")
                _ip("-n", ns, "link", "set", "eth0", "up")
                _ip("-n", self.switch, "link", "set", "p-" + h, "master", "br0")
                _ip("-n", self.switch, "link", "set", "p-" + h, "up")
            with open(self.hosts_file, "w") as f:
                f.write("".join(self.addr(h) + "\n" for h in self.hosts))
            if self.want_sshd:
                self._start_sshd()
        except BaseException:
            self.down()
            raise
        return self

    def _on_signal(self, sig, _frame):
        self.down()
        sys.exit(128 + sig)

    def down(self):
        if not self._up:
            return
        self._up = False
        for p in self.procs:
            if p.poll() is None:
                p.kill()
        for p in self.procs:
            try:
                p.wait(timeout=5)
            except subprocess.TimeoutExpired:
                pass
        for h in self.hosts:
            if self.ns(h) in _namespaces():
                _delete_ns(self.ns(h))
        _delete_ns(self.switch)
        shutil.rmtree(self.dir, ignore_errors=True)
        for sig, old in self._old_handlers.items():
            signal.signal(sig, old)

    # --- using it -----------------------------------------------------------------------------
    def argv(self, host, cmd):
        """cmd inside host's network namespace, with its own UTS namespace whose hostname is the
        host's name (so gethostname() tells the hosts apart, as on separate machines)."""
        return ["ip", "netns", "exec", self.ns(host), "unshare", "--uts", "--", "sh", "-c",
                'hostname "$0" && exec "$@"', host] + list(cmd)

    def popen(self, host, cmd, **kw):
        """Starts cmd inside host's namespace; killed at teardown if still running."""
        p = subprocess.Popen(self.argv(host, cmd), **kw)
        self.procs.append(p)
        return p

    def run(self, host, cmd, **kw):
        return subprocess.run(self.argv(host, cmd), **kw)

    def link(self, host, up):
        """Plugs (up) or unplugs (down) host's cable at the switch."""
        _ip("-n", self.switch, "link", "set", "p-" + host, "up" if up else "down")

    def ssh_argv(self, from_host, to_host, cmd):
        """ssh from one host's namespace to another's sshd, as root with the test key."""
        if not self.sshd:
            raise RuntimeError("cluster started without sshd")
        return self.argv(from_host, ["ssh", "-F", self.ssh_config, self.addr(to_host)] + list(cmd))

    # --- sshd -----------------------------------------------------------------------------------
    def _start_sshd(self):
        why = check_sshd()
        if why:
            raise RuntimeError(why)
        os.makedirs("/run/sshd", mode=0o755, exist_ok=True)
        keygen = ["ssh-keygen", "-q", "-t", "ed25519", "-N", ""]
        subprocess.run(keygen + ["-f", os.path.join(self.dir, "host_key"), "-C", "ssc-test-host"], check=True)
        subprocess.run(keygen + ["-f", self.ssh_key, "-C", "ssc-test-user"], check=True)
        shutil.copy(self.ssh_key + ".pub", os.path.join(self.dir, "authorized_keys"))
        host_pub = open(os.path.join(self.dir, "host_key.pub")).read().split()
        with open(os.path.join(self.dir, "known_hosts"), "w") as f:
            for h in self.hosts:
                f.write(f"{self.addr(h)} {host_pub[0]} {host_pub[1]}\n")
        with open(self.ssh_config, "w") as f:
            f.write(f"Host *\n  User root\n  IdentityFile {self.ssh_key}\n  IdentitiesOnly yes\n"
                    f"  UserKnownHostsFile {self.dir}/known_hosts\n  GlobalKnownHostsFile /dev/null\n"
                    "  StrictHostKeyChecking yes\n  BatchMode yes\n  PasswordAuthentication no\n"
                    "  ConnectTimeout 5\n  ServerAliveInterval 2\n  ServerAliveCountMax 3\n"
                    "  LogLevel ERROR\n")
        for h in self.hosts:
            conf = os.path.join(self.dir, f"sshd_{h}.conf")
            with open(conf, "w") as f:
                # StrictModes off: the keys live in a temp dir under /tmp (world-writable).
                f.write(f"ListenAddress {self.addr(h)}\nPort 22\nHostKey {self.dir}/host_key\n"
                        f"PidFile {self.dir}/sshd_{h}.pid\nAuthorizedKeysFile {self.dir}/authorized_keys\n"
                        "PermitRootLogin prohibit-password\nPubkeyAuthentication yes\nPasswordAuthentication no\n"
                        "KbdInteractiveAuthentication no\nUsePAM no\nStrictModes no\nAllowTcpForwarding no\n"
                        "X11Forwarding no\nPrintMotd no\nAcceptEnv none\nLogLevel ERROR\n")
            log = open(os.path.join(self.dir, f"sshd_{h}.log"), "w")
            # -D: stays in the foreground, so it is our child and dies with the namespace.
            self.sshd[h] = self.popen(h, ["/usr/sbin/sshd", "-D", "-e", "-f", conf], stdout=log, stderr=log)
        self._wait_ssh()

    def _wait_ssh(self):
        """Until every host's sshd takes a login, tried on all hosts at once: a login also runs the
        user's shell start-up (~/.bashrc), which takes seconds on some machines."""
        deadline = time.time() + 20
        tries = {h: None for h in self.hosts}
        while tries:
            for h, p in list(tries.items()):
                if p is not None and p.poll() is None:
                    continue
                if p is not None and p.returncode == 0:
                    del tries[h]
                    continue
                if p is not None and (self.sshd[h].poll() is not None or time.time() > deadline):
                    log = open(os.path.join(self.dir, f"sshd_{h}.log")).read().strip()
                    raise RuntimeError(f"sshd of {h} not reachable: {p.stderr.read().strip()} {log}")
                tries[h] = subprocess.Popen(self.ssh_argv(h, h, ["true"]), stdout=subprocess.DEVNULL,
                                            stderr=subprocess.PIPE, text=True)
            time.sleep(0.1)

    def state(self):
        return {"prefix": self.prefix, "dir": self.dir, "sshd": bool(self.sshd),
                "hosts": {h: {"ns": self.ns(h), "addr": self.addr(h)} for h in self.hosts},
                "hosts_file": self.hosts_file, "ssh_config": self.ssh_config, "ssh_key": self.ssh_key}


def _load(state_path):
    with open(state_path) as f:
        s = json.load(f)
    c = Cluster(list(s["hosts"]), prefix=s["prefix"], workdir=s["dir"])
    c._up = True
    return c


def main(argv):
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0
    cmd = argv[0]
    if cmd == "check":
        why = check() or (check_sshd() if "--sshd" in argv else None)
        if why:
            print(f"SKIP: {why}", file=sys.stderr)
            return SKIP
        return 0
    if cmd == "up" and len(argv) >= 3 and argv[2] == "--hosts":
        why = check() or (check_sshd() if "--sshd" in argv else None)
        if why:
            print(f"SKIP: {why}", file=sys.stderr)
            return SKIP
        # A named prefix (the state file's pid is the caller's shell, which stays alive).
        c = Cluster(argv[3].split(","), sshd="--sshd" in argv, prefix=f"sscmh{os.getppid()}-")
        c.up()
        # The sshds must outlive this command: they are detached from our exit / signal teardown.
        c._up = False
        atexit.unregister(c.down)
        for sig, old in c._old_handlers.items():
            signal.signal(sig, old)
        with open(argv[1], "w") as f:
            json.dump(c.state(), f)
        print(json.dumps(c.state()))
        return 0
    if cmd == "down" and len(argv) == 2:
        if not os.path.exists(argv[1]):
            return 0
        c = _load(argv[1])
        c.down()
        os.remove(argv[1])
        return 0
    if cmd == "link" and len(argv) == 4 and argv[3] in ("up", "down"):
        _load(argv[1]).link(argv[2], argv[3] == "up")
        return 0
    if cmd == "exec" and len(argv) >= 5 and argv[3] == "--":
        c = _load(argv[1])
        os.execvp("ip", c.argv(argv[2], argv[4:]))
    print(f"netns.py: bad arguments {argv} (see --help)", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
