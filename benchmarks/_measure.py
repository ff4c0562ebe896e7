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


def machine():
    """What the timings ran on: CPU model, the CPU LLVM compiles for, cores, L2 per core and L3 [KiB],
    the operating system, Python and numba versions (read from /proc and /sys where there is one; None where not)."""
    import platform

    def cache_kib(index):
        try:
            size = Path(f"/sys/devices/system/cpu/cpu0/cache/index{index}/size").read_text().strip()
            return int(size[:-1]) * (1024 if size.endswith("M") else 1) if size[-1] in "KM" else int(size)
        except (OSError, ValueError, IndexError):
            return None

    model = None
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        import llvmlite.binding as llvm
        import numba
        llvm_cpu, numba_version = llvm.get_host_cpu_name(), numba.__version__
    except ImportError:
        llvm_cpu = numba_version = None
    return dict(cpu_model=model or platform.processor() or platform.machine(), llvm_cpu=llvm_cpu,
                cores=os.cpu_count(), l2_kib_per_core=cache_kib(2), l3_kib=cache_kib(3),
                platform=platform.platform(), python=platform.python_version(), numba=numba_version)
