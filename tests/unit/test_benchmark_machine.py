"""benchmarks/machine.py: the machine record every benchmark JSON carries."""

import importlib.util
import math
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _machine():
    spec = importlib.util.spec_from_file_location("bench_machine", ROOT / "benchmarks" / "machine.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_machine_info_names_the_cpu_and_times_the_reference_kernel():
    info = _machine().machine_info()
    assert info["cpus"] >= 1
    assert isinstance(info["cpu_model"], str) and info["cpu_model"]
    # one float32 (12,800 x 32) @ (32 x 32) product and a sigmoid: well under a second on any CPU
    assert math.isfinite(info["reference_kernel_ms"]) and 0.0 < info["reference_kernel_ms"] < 1000.0
