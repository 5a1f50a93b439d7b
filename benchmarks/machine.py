"""What machine a benchmark ran on, so that results from different sessions can be compared.

The same 2-core kind of machine is not always the same CPU: on 2026-12-21 a clean
`snakemake -j2 all` took 612 s on an AMD EPYC (family 23, AVX2) where it had taken 224 s on
2026-12-20, and the closed loop ran 2.6-3.1x slower at every batch size (docs/control.md).
Every benchmark JSON therefore records the CPU and a fixed reference kernel: a float32
(12,800 x 32) @ (32 x 32) product followed by a logistic sigmoid, the shape of one layer
of the planner's surrogate rollout (batch 100 x CEM population 128), timed with numpy in a
child process whose BLAS runs on one thread. A figure from another machine
scales roughly with the ratio of the two reference times.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import time


def _cpu() -> tuple[str | None, list[str]]:
    """CPU model name and its AVX/FMA flags, from the first processor in /proc/cpuinfo."""
    model, flags = None, []
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                key, _, value = line.partition(":")
                key = key.strip().lower()
                if key == "model name" and model is None:
                    model = value.strip()
                elif key == "flags" and not flags:
                    flags = sorted(f for f in set(value.split()) if f.startswith(("avx", "fma")))
    except OSError:
        pass
    return model or platform.processor() or None, flags


def reference_kernel_ms(repeats: int = 30) -> float:
    """Median wall time [ms] of the reference kernel (module docstring) over ``repeats``."""
    import numpy as np

    rng = np.random.default_rng(0)
    x = rng.standard_normal((12_800, 32), dtype=np.float32)
    w = rng.standard_normal((32, 32), dtype=np.float32) / np.float32(32**0.5)
    out = np.empty_like(x)
    times = []
    for _ in range(repeats + 3):  # 3 warm-up calls
        t0 = time.perf_counter()
        np.matmul(x, w, out=out)
        np.negative(out, out=out)
        np.exp(out, out=out)
        out += 1.0
        np.reciprocal(out, out=out)
        times.append(time.perf_counter() - t0)
    times = sorted(times[3:])
    return 1e3 * times[len(times) // 2]


def reference_kernel_ms_one_thread() -> float:
    """:func:`reference_kernel_ms` in a child process whose BLAS runs on one thread."""
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    code = f"import sys; sys.path.insert(0, {os.path.dirname(os.path.abspath(__file__))!r}); " \
           "import machine; print(machine.reference_kernel_ms())"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def machine_info() -> dict:
    """CPU model, vector flags, core count, load and the reference kernel time of this machine."""
    import numpy as np

    model, flags = _cpu()
    return {
        "cpu_model": model,
        "cpu_vector_flags": flags,
        "cpus": os.cpu_count(),
        "load_average_1min": os.getloadavg()[0],
        "python": platform.python_version(),
        "numpy": np.__version__,
        "reference_kernel_ms": round(reference_kernel_ms_one_thread(), 4),
    }


def keep_heap() -> bool:
    """Stop glibc from trimming the heap after every free, as run.sh does for the workflow
    (for the benchmarks run with ``.venv/bin/python``: plant.py, atlas.py).

    The plant's temporaries (80 kB for a batch of 10,000) sit at the top of the heap; with
    glibc's default 128 kB trim threshold, freeing them returns the pages to the kernel and
    the next step faults them in again. Measured here: ~2.7e7 or ~4.5e7 scenario-steps/s
    depending on the process, ~4.9e7 in every process with trimming off. run.sh sets the
    same through MALLOC_TRIM_THRESHOLD_ / MALLOC_TOP_PAD_ / MALLOC_MMAP_THRESHOLD_ for the workflow."""
    import ctypes
    import ctypes.util

    name = ctypes.util.find_library("c")
    if not name:
        return False
    libc = ctypes.CDLL(name)
    m_trim_threshold, m_top_pad, m_mmap_threshold = -1, -2, -3
    # the mmap threshold as run.sh sets it (32 MiB): fixing the other two freezes it at 128 kB
    return bool(libc.mallopt(m_trim_threshold, 2**31 - 1) and libc.mallopt(m_top_pad, 64 << 20)
                and libc.mallopt(m_mmap_threshold, 32 << 20))


if __name__ == "__main__":
    print(json.dumps(machine_info(), indent=2))
