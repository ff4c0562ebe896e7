"""Shared by the benchmark scripts: peak memory of this process and of child commands."""
import os
import resource
from pathlib import Path


def proc_status_mb(key):
    """VmRSS / VmHWM of this process [MiB] from /proc (VmHWM starts fresh at exec, unlike ru_maxrss)."""
    try:
        for line in open("/proc/self/status"):
            if line.startswith(key + ":"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def timed_cmd(cmd, rss_file):
    """Wrap ``cmd`` in /usr/bin/time (if present) so that the peak RSS is the command's own:
    Linux carries ru_maxrss over fork+exec, so wait4 from a large parent would report the parent's."""
    if os.path.exists("/usr/bin/time"):
        return ["/usr/bin/time", "-f", "%M", "-o", str(rss_file)] + list(cmd)
    return list(cmd)


def read_rss(rss_file, fallback):
    try:
        return int(Path(rss_file).read_text().split()[-1]) / 1024.0
    except (OSError, ValueError, IndexError):
        return fallback


from jcfpm.reporting.record import machine  # noqa: E402,F401  (what a timing ran on: the record's stamp uses it too)
