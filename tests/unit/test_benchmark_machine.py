"""benchmarks/machine.py: the machine record every benchmark JSON carries."""

import math


def test_machine_info_names_the_cpu_and_times_the_reference_kernel(repo_script):
    info = repo_script("benchmarks/machine.py").machine_info()
    assert info["cpus"] >= 1
    assert isinstance(info["cpu_model"], str) and info["cpu_model"]
    # one float32 (12,800 x 32) @ (32 x 32) product and a sigmoid: well under a second on any CPU
    assert math.isfinite(info["reference_kernel_ms"]) and 0.0 < info["reference_kernel_ms"] < 1000.0
