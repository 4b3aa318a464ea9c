"""Per-task cost of HyperQueue: N one-process tasks on a LocalCluster.

Usage: python3 bench/hq_tasks.py N PROGRAM [ARGS...]   (task i gets i appended)
Prints `hq_tasks N`, `hq_wall_s`, `hq_us_per_task`. The PyPI wheel ships no
`hq` binary: its server and worker run inside this process (FFI).
"""
import os
import resource
import sys
import tempfile
import time

from hyperqueue import Job, LocalCluster
from hyperqueue.cluster import WorkerConfig


def main():
    n = int(sys.argv[1])
    program = sys.argv[2:]
    # Tasks get the role variable explicitly (the echo-unit binary needs it).
    env = {k: v for k, v in os.environ.items() if k.startswith("GF_BENCH_")}
    # HyperQueue writes each task's stdout/stderr into the task's cwd.
    with tempfile.TemporaryDirectory() as d:
        with LocalCluster(server_dir=d, worker_config=WorkerConfig(cores=2)) as cluster:
            client = cluster.client()
            # Warm up: the worker connects and runs one task.
            warm = Job()
            warm.program(program + ["0"], env=env, cwd=d)
            client.wait_for_jobs([client.submit(warm)])
            job = Job()
            for i in range(n):
                job.program(program + [str(i)], env=env, cwd=d)
            t0 = time.perf_counter()
            client.wait_for_jobs([client.submit(job)])
            wall = time.perf_counter() - t0
    ru = resource.getrusage(resource.RUSAGE_SELF)
    print(f"hq_tasks {n}")
    print(f"hq_wall_s {wall:.4f}")
    print(f"hq_us_per_task {wall / n * 1e6:.1f}")
    print(f"hq_cpu_s_incl_server {ru.ru_utime + ru.ru_stime:.3f}")


if __name__ == "__main__":
    main()
