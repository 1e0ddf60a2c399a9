"""A throwaway one-node SLURM cluster on this machine (Debian slurm-wlm + munge 22.05, as root).

Everything lives in one temporary directory: slurm.conf, a private munge key and socket, the
controller's state, slurmd's spool, pid and log files. The three daemons (munged, slurmctld, slurmd)
run in the foreground as children of this process, on free TCP ports, so nothing in /etc, /run or the
system's services is touched and `stop()` knows exactly what to end. Clients (sbatch, squeue,
scontrol, and Snakemake's SLURM plugin, which runs them) find the cluster through `SLURM_CONF`:
use `cluster.env()` as the environment of anything that talks to it.

The configuration is the one ENVIRONMENT.md describes, checked on a Debian 12 machine.
"""

import ctypes
import os
import pwd
import shutil
import signal
import socket
import subprocess
import tempfile
import time
from pathlib import Path

PACKAGES = ("slurm-wlm", "munge")
DAEMONS = ("munged", "slurmctld", "slurmd")


# How long slurmctld keeps a finished job (s). Without accounting, squeue is the only status check
# (profiles/slurm-test) and a job it has forgotten is never seen to finish: every test run through
# this cluster must end well within it (tests/test_slurm.py's SNAKEMAKE_TIMEOUT), however loaded the
# machine is.
MIN_JOB_AGE_S = 3600


def unavailable_reason():
    """Why a cluster cannot be brought up here, or None if it can."""
    if os.geteuid() != 0:
        return "the one-node SLURM cluster needs root (slurmd runs as root, munged as user munge)"
    missing = [p for p in PACKAGES if subprocess.run(["dpkg", "-s", p], capture_output=True).returncode != 0]
    if missing:
        return f"Debian packages {' '.join(missing)} not installed (tools/install.sh test installs them)"
    for exe in ("munged", "mungekey", "slurmctld", "slurmd", "sbatch", "squeue", "sinfo"):
        if not _which(exe):
            return f"{exe} not found although {' '.join(PACKAGES)} are installed"
    try:
        pwd.getpwnam("munge")
    except KeyError:
        return "user munge missing (the munge package creates it)"
    return None


def _which(exe):
    return shutil.which(exe, path=os.environ.get("PATH", "") + ":/usr/sbin:/sbin")


def _die_with_parent():
    """In the child before exec: SIGTERM when the process that started it dies, even by SIGKILL, so
    a killed test run does not leave daemons behind (Linux prctl PR_SET_PDEATHSIG)."""
    ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM, 0, 0, 0)


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _memory_mb():
    with open("/proc/meminfo") as f:
        for line in f:
            if line.startswith("MemTotal:"):
                return int(line.split()[1]) // 1024
    raise RuntimeError("no MemTotal in /proc/meminfo")


class Cluster:
    """`with Cluster() as c: subprocess.run([...], env=c.env())`; `stop()` is idempotent."""

    def __init__(self, startup_timeout=90):
        self.startup_timeout = startup_timeout
        self.root = None
        self.procs = {}

    # -- setup -------------------------------------------------------------------------------

    def start(self):
        # mkdtemp: 0700, owned by root; opened to 0755 so munged (user munge) reaches its own dir
        self.root = Path(tempfile.mkdtemp(prefix="slurm-test-"))
        self.root.chmod(0o755)
        self.conf = self.root / "slurm.conf"
        try:
            self._start_munge()
            self._write_conf()
            self._start("slurmctld", [_which("slurmctld"), "-D", "-f", str(self.conf)])
            self._wait(
                lambda: "is UP" in self.run("scontrol", "ping", check=False).stdout, "slurmctld answering scontrol ping"
            )
            self._start("slurmd", [_which("slurmd"), "-D", "-N", "localhost", "-f", str(self.conf)])
            self._wait(self._node_idle, "the node idle in sinfo")
        except BaseException:
            self.stop()
            raise
        return self

    def _start_munge(self):
        munge = pwd.getpwnam("munge")
        mdir = self.root / "munge"
        mdir.mkdir()
        mdir.chmod(0o755)  # munged wants its socket directory executable by all (clients connect)
        key = mdir / "munge.key"
        # a private key: the machine's /etc/munge/munge.key (if any) is neither needed nor changed
        subprocess.run(
            [_which("mungekey"), "--create", f"--keyfile={key}"], check=True, capture_output=True, timeout=30
        )
        for path in (mdir, key):
            os.chown(path, munge.pw_uid, munge.pw_gid)
        key.chmod(0o600)
        self.munge_socket = mdir / "munge.socket"
        self._start(
            "munged",
            [
                _which("munged"),
                "--foreground",
                f"--socket={self.munge_socket}",
                f"--key-file={key}",
                f"--pid-file={mdir / 'munged.pid'}",
                f"--log-file={mdir / 'munged.log'}",
                f"--seed-file={mdir / 'munged.seed'}",
            ],
            user=munge.pw_uid,
            group=munge.pw_gid,
        )
        self._wait(lambda: self.munge_socket.exists(), "the munge socket")

    def _write_conf(self):
        for sub in ("state", "spool"):
            (self.root / sub).mkdir()
        r = self.root
        self.conf.write_text(
            "\n".join(
                [
                    "# one-node test cluster (tests/slurm_cluster.py); settings from ENVIRONMENT.md",
                    "ClusterName=snaketest",
                    "SlurmctldHost=localhost",
                    f"SlurmctldPort={_free_port()}",
                    f"SlurmdPort={_free_port()}",
                    "SlurmUser=root",
                    "AuthType=auth/munge",
                    "CredType=cred/munge",
                    f"AuthInfo=socket={self.munge_socket}",
                    f"StateSaveLocation={r / 'state'}",
                    f"SlurmdSpoolDir={r / 'spool'}",
                    f"SlurmctldPidFile={r / 'slurmctld.pid'}",
                    f"SlurmdPidFile={r / 'slurmd.pid'}",
                    f"SlurmctldLogFile={r / 'slurmctld.log'}",
                    f"SlurmdLogFile={r / 'slurmd.log'}",
                    f"PlugStackConfig={r / 'plugstack.conf'}",
                    "AccountingStorageType=accounting_storage/none",
                    "JobAcctGatherType=jobacct_gather/none",
                    "JobCompType=jobcomp/none",
                    "ProctrackType=proctrack/linuxproc",
                    "TaskPlugin=task/none",
                    "SelectType=select/cons_tres",
                    "SelectTypeParameters=CR_Core_Memory",
                    "SchedulerType=sched/backfill",
                    "MpiDefault=none",
                    # finished jobs stay visible to squeue for MIN_JOB_AGE_S: the status check without
                    # accounting, and the tests' listing of a run's jobs after it, rely on it
                    f"MinJobAge={MIN_JOB_AGE_S}",
                    "ReturnToService=2",
                    "KillWait=5",
                    "InactiveLimit=0",
                    # leave some memory to the OS: slurmd drains a node that reports less than configured
                    f"NodeName=localhost NodeAddr=127.0.0.1 CPUs={os.cpu_count()} "
                    f"RealMemory={int(_memory_mb() * 0.9)} State=UNKNOWN",
                    "PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP",
                    "",
                ]
            )
        )
        (r / "plugstack.conf").write_text("")
        # Snakemake's slurm-jobstep plugin (0.6.1) starts each non-array job's step with `srun` in
        # an environment stripped of every SLURM_* variable except the allocation's ids, so a nested
        # srun cannot find a slurm.conf that is only named by SLURM_CONF (a real cluster has it at
        # the default path or runs configless). A shim first on the jobs' PATH puts it back.
        (r / "bin").mkdir()
        shim = r / "bin" / "srun"
        shim.write_text(f'#!/bin/sh\nSLURM_CONF={self.conf} exec {_which("srun")} "$@"\n')
        shim.chmod(0o755)

    def _start(self, name, command, **kwargs):
        log = open(self.root / f"{name}.out", "w")
        self.procs[name] = subprocess.Popen(
            command,
            stdin=subprocess.DEVNULL,
            stdout=log,
            stderr=log,
            env=self.env(),
            start_new_session=True,
            preexec_fn=_die_with_parent,
            **kwargs,
        )
        log.close()

    def _wait(self, ready, what):
        deadline = time.monotonic() + self.startup_timeout
        while time.monotonic() < deadline:
            for name, proc in self.procs.items():
                if proc.poll() is not None:
                    raise RuntimeError(f"{name} exited ({proc.returncode}) while waiting for {what}\n" + self.logs())
            if ready():
                return
            time.sleep(0.5)
        raise RuntimeError(f"timed out after {self.startup_timeout} s waiting for {what}\n" + self.logs())

    def _node_idle(self):
        out = self.run("sinfo", "--noheader", "--Node", "--format=%N %t", check=False).stdout.split()
        return out[:2] == ["localhost", "idle"]

    # -- use -------------------------------------------------------------------------------------

    def env(self, base=None):
        env = dict(os.environ if base is None else base)
        env["SLURM_CONF"] = str(self.conf)
        env["PATH"] = f"{self.root / 'bin'}:{env.get('PATH', '')}"
        for var in [v for v in env if v.startswith(("SLURM_", "SBATCH_", "SRUN_", "SQUEUE_"))]:
            if var != "SLURM_CONF":  # never inherit another allocation's settings
                del env[var]
        return env

    def run(self, *command, check=True, timeout=30):
        result = subprocess.run(command, capture_output=True, text=True, env=self.env(), timeout=timeout)
        if check and result.returncode != 0:
            raise RuntimeError(f"{' '.join(command)} failed ({result.returncode}): {result.stderr}")
        return result

    def jobs(self):
        """Every job and array task slurmctld still knows (MinJobAge keeps finished ones MIN_JOB_AGE_S):
        a list of dicts with id, state, name (the Snakemake run id) and comment (rule_<name>…)."""
        out = self.run("squeue", "--states=all", "--noheader", "--array", "--format=%i|%T|%j|%k").stdout
        return [
            dict(zip(("id", "state", "name", "comment"), line.split("|", 3), strict=False))
            for line in out.splitlines()
            if line.strip()
        ]

    def logs(self, tail=3000):
        if self.root is None:
            return ""
        text = []
        for path in (
            sorted(self.root.glob("*.log"))
            + sorted(self.root.glob("*.out"))
            + sorted((self.root / "munge").glob("*.log"))
        ):
            try:
                text.append(f"--- {path.name}\n{path.read_text(errors='replace')[-tail:]}")
            except OSError:
                pass
        return "\n".join(text)

    # -- teardown ----------------------------------------------------------------------------

    def stop(self):
        """Cancel the jobs, end the daemons (and any job process left behind), remove the directory."""
        if self.root is None:
            return
        if self.procs.get("slurmctld") and self.procs["slurmctld"].poll() is None:
            self.run("scancel", "--full", "--user=root", check=False)
            deadline = time.monotonic() + 20
            while time.monotonic() < deadline and any(
                j["state"] in ("RUNNING", "COMPLETING", "PENDING") for j in self._safe_jobs()
            ):
                time.sleep(0.5)
        for name in reversed(DAEMONS):  # slurmd, slurmctld, then munged
            proc = self.procs.get(name)
            if proc is None or proc.poll() is not None:
                continue
            proc.terminate()
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout=10)
        self._kill_leftovers()
        shutil.rmtree(self.root, ignore_errors=True)
        self.root = None
        self.procs = {}

    def _safe_jobs(self):
        try:
            return self.jobs()
        except (RuntimeError, subprocess.TimeoutExpired):
            return []

    def _kill_leftovers(self):
        """slurmstepd and job processes outlive slurmd; they all carry our SLURM_CONF."""
        marker = f"SLURM_CONF={self.conf}".encode()
        for _ in range(3):
            found = []
            for pid in (p for p in os.listdir("/proc") if p.isdigit()):
                try:
                    environ = Path(f"/proc/{pid}/environ").read_bytes()
                except OSError:
                    continue
                if int(pid) != os.getpid() and marker in environ.split(b"\0"):
                    found.append(int(pid))
            if not found:
                return
            for pid in found:
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            time.sleep(0.5)

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()
