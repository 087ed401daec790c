"""Machine and thread facts recorded beside every benchmark result."""

import os
import platform


def machine_info() -> dict:
    import numba
    import numpy

    cpu = platform.processor() or ""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "logical_cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "numba": numba.__version__,
        "numba_threads": numba.config.NUMBA_NUM_THREADS,
        "kernel_threads_used": 1,
        "platform": platform.platform(),
    }


def write_section(name: str, lines: list[str]) -> None:
    """Replace (or append) the section ``<!-- name: ... -->`` ... ``<!-- /name -->`` of
    benchmarks/RESULTS.md with ``lines`` (which carry the markers themselves)."""
    from pathlib import Path

    path = Path(__file__).resolve().parent / "RESULTS.md"
    text = path.read_text() if path.exists() else "# Benchmark results\n\n"
    start, end = f"<!-- {name}:", f"<!-- /{name} -->"
    if start in text:
        a = text.index(start)
        b = text.index(end) + len(end)
        text = text[:a] + "\n".join(lines) + text[b:]
    else:
        text = text.rstrip() + "\n\n" + "\n".join(lines) + "\n"
    path.write_text(text)


def save_results(name: str, res: dict) -> None:
    """Print a benchmark's results as JSON and keep them in benchmarks/results/NAME.json."""
    import json
    from pathlib import Path

    text = json.dumps(res, indent=1)
    print(text)
    folder = Path(__file__).resolve().parent / "results"
    folder.mkdir(exist_ok=True)
    (folder / f"{name}.json").write_text(text)
