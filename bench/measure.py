"""Runs one command and measures it and its process tree.

Usage: python3 bench/measure.py PREFIX -- COMMAND...

Prints `PREFIX_<figure> value` lines:
  wall_s                 wall time
  cpu_s                  user+sys of the command and every descendant it
                         waited for (wait4 of the command)
  coord_cpu_s            the command's own user+sys (last /proc sample)
  workers_cpu_s          its children's user+sys (last sample of each)
  coord_peak_rss_kib     the command's VmHWM
  worker_peak_rss_kib    the largest VmHWM of any child
  workers                how many child processes were seen
  worker_cpu_each_s      each child's user+sys, comma-separated
  shm_peak_kib           peak allocated size of the run's /dev/shm files
  shm_peak_apparent_kib  peak apparent size of those files
  others_cpu_s           CPU the rest of the machine used meanwhile
                         (/proc/stat busy time less cpu_s)
  steal_s                CPU time the hypervisor stole meanwhile
Samples every 20 ms, so CPU times of processes miss at most their last
20 ms.
"""
import os
import subprocess
import sys
import time

TICK = os.sysconf("SC_CLK_TCK")


def stat(pid):
    """(ppid, user+sys seconds) of pid, or None when it is gone."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            s = f.read()
    except OSError:
        return None
    rest = s[s.rindex(")") + 2 :].split()
    return int(rest[1]), (int(rest[11]) + int(rest[12])) / TICK


def hwm_kib(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return 0


def children(pid):
    out = []
    try:
        for task in os.listdir(f"/proc/{pid}/task"):
            with open(f"/proc/{pid}/task/{task}/children") as f:
                out += [int(c) for c in f.read().split()]
    except OSError:
        pass
    return out


def shm_kib(prefix):
    alloc = apparent = 0
    try:
        for name in os.listdir("/dev/shm"):
            if name.startswith(prefix):
                try:
                    st = os.stat(os.path.join("/dev/shm", name))
                except OSError:
                    continue
                alloc += st.st_blocks * 512
                apparent += st.st_size
    except OSError:
        pass
    return alloc // 1024, apparent // 1024


def machine():
    """(busy, steal) seconds of all CPUs since boot, from /proc/stat."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    # user nice system idle iowait irq softirq steal
    return (v[0] + v[1] + v[2] + v[5] + v[6]) / TICK, v[7] / TICK


def main():
    prefix = sys.argv[1]
    cmd = sys.argv[sys.argv.index("--") + 1 :]
    busy0, steal0 = machine()
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd)
    coord_cpu = 0.0
    coord_hwm = 0
    workers = {}  # pid -> (cpu, hwm)
    shm = (0, 0)
    status = None
    while status is None:
        s = stat(proc.pid)
        if s is not None:
            coord_cpu = s[1]
            coord_hwm = max(coord_hwm, hwm_kib(proc.pid))
        for c in children(proc.pid):
            cs = stat(c)
            if cs is not None:
                prev = workers.get(c, (0.0, 0))
                workers[c] = (max(prev[0], cs[1]), max(prev[1], hwm_kib(c)))
        # The run's files: gf_<uid>_<run id>_, the run id starting with
        # the coordinator's pid in hex (protocol::run::RunId::generate).
        a, b = shm_kib(f"gf_{os.geteuid()}_{proc.pid:x}g")
        shm = (max(shm[0], a), max(shm[1], b))
        time.sleep(0.02)
        pid, st, ru = os.wait4(proc.pid, os.WNOHANG)
        if pid != 0:
            status = st
            wall = time.perf_counter() - t0
            total = ru.ru_utime + ru.ru_stime
    busy1, steal1 = machine()
    code = os.waitstatus_to_exitcode(status)
    print(f"{prefix}_exit {code}")
    print(f"{prefix}_wall_s {wall:.2f}")
    print(f"{prefix}_cpu_s {total:.2f}")
    print(f"{prefix}_coord_cpu_s {coord_cpu:.2f}")
    print(f"{prefix}_workers_cpu_s {sum(c for c, _ in workers.values()):.2f}")
    print(f"{prefix}_coord_peak_rss_kib {coord_hwm}")
    print(f"{prefix}_worker_peak_rss_kib {max((h for _, h in workers.values()), default=0)}")
    print(f"{prefix}_workers {len(workers)}")
    each = ",".join(f"{c:.2f}" for c, _ in workers.values())
    print(f"{prefix}_worker_cpu_each_s {each or '-'}")
    print(f"{prefix}_shm_peak_kib {shm[0]}")
    print(f"{prefix}_shm_peak_apparent_kib {shm[1]}")
    print(f"{prefix}_others_cpu_s {max(0.0, busy1 - busy0 - total):.2f}")
    print(f"{prefix}_steal_s {steal1 - steal0:.2f}")
    sys.exit(code)


if __name__ == "__main__":
    main()
