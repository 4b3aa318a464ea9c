"""Issue 7's ratios from the figures of one bench/run.sh run (markdown).

Usage: python3 bench/ratios.py bench/out/figures.txt
"""
import sys


def load(path):
    f = {}
    for line in open(path):
        parts = line.split()
        if len(parts) >= 2:
            try:
                f[parts[0]] = float(parts[1])
            except ValueError:
                f[parts[0]] = parts[1]
    return f


def main():
    f = load(sys.argv[1])
    g = lambda k: f.get(k)  # noqa: E731
    rows = []

    def row(what, value, fmt, target, ok):
        shown = "n/a" if value is None else fmt.format(value)
        verdict = "n/a" if value is None else ("met" if ok(value) else "**missed**")
        rows.append((what, shown, target, verdict))

    def ratio(a, b):
        return None if g(a) is None or g(b) in (None, 0) else g(a) / g(b)

    row("farm(2) / in-process wall, default manifest", ratio("w2_wall_s", "w0_wall_s"),
        "{:.3f}", "<= 1.05", lambda v: v <= 1.05)
    row("speedup 2 workers over 1", ratio("w1_wall_s", "w2_wall_s"),
        "{:.2f}", ">= 1.8", lambda v: v >= 1.8)
    row("amortised dispatch, farm(2) echo, µs/unit", g("farm2_us_per_unit"),
        "{:.3f}", "<= 2", lambda v: v <= 2)
    for tool in ("parallel", "hq", "xargs"):
        row(f"{tool} per task / farm(2) per unit", ratio(f"{tool}_us_per_task", "farm2_us_per_unit"),
            "{:.0f}x", ">= 100x" if tool != "xargs" else "(context)", lambda v: v >= 100)
    row("coordinator CPU / run CPU, farm(2)", ratio("w2_coord_cpu_s", "w2_cpu_s"),
        "{:.2%}", "small (<= 5%)", lambda v: v <= 0.05)

    print("| target | measured | goal | verdict |")
    print("|---|---:|---|---|")
    for r in rows:
        print("| " + " | ".join(r) + " |")

    print()
    print("Context (same run):")
    ctx = [
        ("farm(2) / in-process CPU (work inflation)", ratio("w2_cpu_s", "w0_cpu_s"), "{:.3f}"),
        ("farm(1) / in-process CPU", ratio("w1_cpu_s", "w0_cpu_s"), "{:.3f}"),
        ("in-process CPU use, cores", ratio("w0_cpu_s", "w0_wall_s"), "{:.2f}"),
        ("farm(2) CPU use, cores", ratio("w2_cpu_s", "w2_wall_s"), "{:.2f}"),
        ("farm(1) CPU use, cores", ratio("w1_cpu_s", "w1_wall_s"), "{:.2f}"),
        ("others' CPU during in-process run, s", g("w0_others_cpu_s"), "{:.1f}"),
        ("others' CPU during farm(2) run, s", g("w2_others_cpu_s"), "{:.1f}"),
        ("others' CPU during farm(1) run, s", g("w1_others_cpu_s"), "{:.1f}"),
        ("iceoryx2 round trip median / UDS median", ratio("iox_rt_median_us", "uds_rt_median_us"), "{:.2f}"),
        ("farm(2) echo / in-process echo per unit", ratio("farm2_us_per_unit", "inprocess_us_per_unit"), "{:.2f}"),
        ("farm(2), batch size 1, µs/unit", g("farm2_batch1_us_per_unit"), "{:.2f}"),
    ]
    for what, v, fmt in ctx:
        print(f"- {what}: {'n/a' if v is None else fmt.format(v)}")


if __name__ == "__main__":
    main()
