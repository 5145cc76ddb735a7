"""A throw-away one-node Slurm cluster on this machine, for the farm's
tests and benchmark (tests/blender/test_farm_slurm.py,
bench/blender/farm_slurm.py). Not a test itself.

    with slurm_cluster.Cluster() as cluster:
        env = cluster.env          # SLURM_CONF set: sbatch, squeue ... use it
        ...

Everything lives in a temporary folder: a munge key made for the run and
munged's socket, pid, log and seed files; slurm.conf; slurmctld's state
and slurmd's spool; their logs. munged, slurmctld and slurmd run in the
foreground as children of this process, on ports picked free, and are
stopped when the block ends, also on failure. The node is this machine
(`hostname -s`) with CPUs = nproc; no accounting (no slurmdbd), so jobs
are known through squeue only, as on a cluster without accounting.

Needs root (slurmd starts the jobs as their user) and Debian's packages
slurm-wlm and munge. why_unavailable() says what is missing."""

import os
import shutil
import socket
import subprocess
import tempfile
import time

PROGRAMS = ("munged", "slurmctld", "slurmd", "sbatch", "squeue", "scancel", "scontrol",
            "sinfo")
START_TIMEOUT_S = 60.0


def why_unavailable():
    """'' when a cluster can be started here, else the reason."""
    if os.geteuid() != 0:
        return "not root (slurmd starts jobs as their user, munged and slurmd need root)"
    missing = [p for p in PROGRAMS if not shutil.which(p, path=os.environ.get(
        "PATH", "") + ":/usr/sbin:/sbin")]
    if missing:
        return "missing %s (Debian packages slurm-wlm and munge)" % ", ".join(missing)
    return ""


def archive_unreachable():
    """Why Debian's package archive cannot be reached from here ('' when it
    can): where ./build.sh would install slurm-wlm and munge from. Asks
    apt's own sources (sources.list, sources.list.d/*.list and *.sources)
    for their hosts and tries a TCP connection to each (5 s)."""
    import glob
    import urllib.parse
    uris = []
    files = ["/etc/apt/sources.list"] + glob.glob("/etc/apt/sources.list.d/*.list") \
        + glob.glob("/etc/apt/sources.list.d/*.sources")
    for name in files:
        try:
            with open(name) as f:
                lines = f.read().splitlines()
        except OSError:
            continue
        for line in lines:
            words = line.split("#", 1)[0].split()
            if words[:1] == ["URIs:"]:
                uris += words[1:]
            elif words[:1] == ["deb"]:
                uris += [w for w in words[1:] if "://" in w][:1]
    hosts = []
    for uri in uris:
        parsed = urllib.parse.urlsplit(uri)
        if parsed.hostname:
            port = parsed.port or (443 if parsed.scheme == "https" else 80)
            if (parsed.hostname, port) not in hosts:
                hosts.append((parsed.hostname, port))
    if not hosts:
        return "no archive in apt's sources"
    errors = []
    for host, port in hosts:
        try:
            socket.create_connection((host, port), timeout=5).close()
            return ""
        except OSError as error:
            errors.append("%s:%d %s" % (host, port, error))
    return "; ".join(errors)


def _free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("", 0))
        return s.getsockname()[1]


def _program(name):
    return shutil.which(name, path=os.environ.get("PATH", "") + ":/usr/sbin:/sbin")


class Cluster:
    def __init__(self, cpus=None, requeue_delay_s=10, keep=False):
        self.cpus = cpus or os.cpu_count() or 1
        self.requeue_delay_s = requeue_delay_s
        self.keep = keep
        self.processes = []
        self.folder = None

    # ---- the files ----

    def _write_key(self):
        key = os.path.join(self.folder, "munge.key")
        with open(key, "wb") as f:
            f.write(os.urandom(1024))
        os.chmod(key, 0o400)
        return key

    def _write_conf(self):
        host = socket.gethostname().split(".")[0]
        self.host = host
        paths = {name: os.path.join(self.folder, name) for name in (
            "state", "spool", "slurmctld.log", "slurmd.log", "slurmctld.pid", "slurmd.pid")}
        for name in ("state", "spool"):
            os.makedirs(paths[name])
        lines = [
            "ClusterName=sunlittest",
            "SlurmctldHost=%s" % host,
            "SlurmctldPort=%d" % _free_port(),
            "SlurmdPort=%d" % _free_port(),
            "SlurmUser=root",
            "SlurmdUser=root",
            "AuthType=auth/munge",
            "CredType=cred/munge",
            # cred_expire also sets how long a requeued job waits before it
            # may start again (slurm.conf(5), AuthInfo; 120 s by default):
            # short here, so that a retried task runs again within the test.
            "AuthInfo=socket=%s,cred_expire=%d" % (self.socket, self.requeue_delay_s),
            "StateSaveLocation=%s" % paths["state"],
            "SlurmdSpoolDir=%s" % paths["spool"],
            "SlurmctldLogFile=%s" % paths["slurmctld.log"],
            "SlurmdLogFile=%s" % paths["slurmd.log"],
            "SlurmctldPidFile=%s" % paths["slurmctld.pid"],
            "SlurmdPidFile=%s" % paths["slurmd.pid"],
            "ProctrackType=proctrack/linuxproc",
            "TaskPlugin=task/none",
            "SelectType=select/cons_tres",
            "SelectTypeParameters=CR_Core",
            "ReturnToService=2",
            "MpiDefault=none",
            "AccountingStorageType=accounting_storage/none",
            "JobAcctGatherType=jobacct_gather/none",
            "JobCompType=jobcomp/none",
            # Quick turnaround for a test: a job's resources are freed as
            # soon as it ends, and the scheduler looks again every second.
            "SchedulerParameters=sched_interval=1",
            "MinJobAge=300",
            "KillWait=5",
            "SlurmctldDebug=info",
            "SlurmdDebug=info",
            "NodeName=%s CPUs=%d State=UNKNOWN" % (host, self.cpus),
            "PartitionName=farm Nodes=%s Default=YES MaxTime=INFINITE State=UP" % host,
        ]
        conf = os.path.join(self.folder, "slurm.conf")
        with open(conf, "w") as f:
            f.write("\n".join(lines) + "\n")
        self.paths = paths
        return conf

    # ---- the daemons ----

    def _start(self, argv, log):
        out = open(os.path.join(self.folder, log), "w")
        process = subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT,
                                   stdin=subprocess.DEVNULL, env=self.env)
        out.close()
        self.processes.append(process)
        return process

    def _wait_for(self, what, ready):
        deadline = time.monotonic() + START_TIMEOUT_S
        while time.monotonic() < deadline:
            for process in self.processes:
                if process.poll() is not None:
                    raise RuntimeError("%s: %s exited with %d while starting:\n%s" % (
                        what, process.args[0], process.returncode, self.logs()))
            if ready():
                return
            time.sleep(0.2)
        raise RuntimeError("%s not ready after %.0f s:\n%s" % (what, START_TIMEOUT_S,
                                                              self.logs()))

    def logs(self, tail=30):
        text = []
        for name in ("munged.log", "munged.out", "slurmctld.log", "slurmctld.out",
                     "slurmd.log", "slurmd.out"):
            path = os.path.join(self.folder, name)
            if os.path.isfile(path):
                lines = open(path, errors="replace").read().splitlines()[-tail:]
                text.append("-- %s\n%s" % (name, "\n".join(lines)))
        return "\n".join(text)

    def _node_idle(self):
        process = subprocess.run(["sinfo", "-h", "-N", "-o", "%T"], capture_output=True,
                                 text=True, env=self.env)
        return process.returncode == 0 and process.stdout.strip() in ("idle", "mixed")

    def start(self):
        why = why_unavailable()
        if why:
            raise RuntimeError("cannot start a Slurm cluster: %s" % why)
        self.folder = tempfile.mkdtemp(prefix="sunlit-slurm-")
        os.chmod(self.folder, 0o755)  # munged refuses group/world-writable folders
        self.socket = os.path.join(self.folder, "munge.socket")
        conf = self._write_conf()
        self.env = dict(os.environ, SLURM_CONF=conf)
        try:
            key = self._write_key()
            self._start([_program("munged"), "--foreground", "--force",
                         "--key-file", key, "--socket", self.socket,
                         "--pid-file", os.path.join(self.folder, "munged.pid"),
                         "--log-file", os.path.join(self.folder, "munged.log"),
                         "--seed-file", os.path.join(self.folder, "munged.seed")],
                        "munged.out")
            self._wait_for("munged", lambda: os.path.exists(self.socket))
            self._start([_program("slurmctld"), "-D", "-c", "-f", conf], "slurmctld.out")
            self._start([_program("slurmd"), "-D", "-f", conf], "slurmd.out")
            self._wait_for("the node", self._node_idle)
        except BaseException:
            self.stop()
            raise
        return self

    def stop(self):
        # Jobs first (their processes are slurmd's children), then the
        # daemons in the reverse order of their start.
        if self.processes and all(p.poll() is None for p in self.processes[:2]):
            subprocess.run(["scancel", "--user=root"], capture_output=True, env=self.env)
        for process in reversed(self.processes):
            if process.poll() is None:
                process.terminate()
                try:
                    process.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()
        self.processes = []
        if self.folder and not self.keep:
            shutil.rmtree(self.folder, ignore_errors=True)

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()
        return False
