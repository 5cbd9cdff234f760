#!/usr/bin/env python3
# Median of N runs of a command: wall time and the child's own peak RSS (wait4), output discarded.
# Usage: scripts/process-time.py N CMD [ARGS...] (docs/runtime.md, "Whole process").
import os, sys, time, statistics, subprocess
n = int(sys.argv[1]); cmd = sys.argv[2:]
walls, rss = [], []
for _ in range(n):
    t = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, ru = os.wait4(p.pid, 0)
    walls.append(time.perf_counter() - t); rss.append(ru.ru_maxrss / 1024)
    assert os.waitstatus_to_exitcode(status) == 0, cmd
print("%-70s wall median %7.1f ms (min %.1f, max %.1f)  peak RSS median %6.1f MB" % (" ".join(cmd)[-70:], 1000*statistics.median(walls), 1000*min(walls), 1000*max(walls), statistics.median(rss)))
