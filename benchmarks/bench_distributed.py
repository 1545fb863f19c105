"""A frame sequence serially and on a 2-worker Dask LocalCluster; the cost model for N machines.

Renders the same ``--frames`` sequence (default 24 frames of the ocean preset at
960x540, balanced quality, 1/24 s apart) twice:

- ``--scheduler local`` (the default): frames one after another, each frame's tiles on
  this machine's forked tile workers;
- ``marineopt.distributed.local_cluster(2)``: 2 worker processes of 1 thread each, one task
  per frame, rendered inline on its worker, the client writing the files.

and checks the two runs gave the same bytes. Then measures the cost model's terms:
the overhead of one Dask task (empty tasks, pipelined and one at a time), the bytes moved
per frame (the task's pickled inputs and its PNG result; for one frame's tiles as tasks,
the scattered prepared frame and the float32 rows), and the compute time of one frame on
one worker core. ``--record`` writes the ``distributed`` section of RESULTS.md, with the
extrapolation to N machines.

Usage::

    .venv/bin/python benchmarks/bench_distributed.py [--frames 24] [--width 960 --height 540]
                                                     [--record]
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import pickle
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _results import cpu_seconds, machine_summary, record_section, section_markers  # noqa: E402

#: Network bandwidth assumed between machines for the extrapolation (gigabit Ethernet's
#: 125 MB/s line rate; an assumption, not measured here: this machine has no second host).
BANDWIDTH_B_S = 125e6


def _noop(x):
    return x


def _warm(scene) -> bool:
    """Render one frame on a worker (imports, sky and IOP tables), as the serial run warms."""
    from marineopt.render.sequence import FrameOutput, render_frame

    render_frame(scene, 0.0, FrameOutput(), workers=1)
    return True


def _cpu() -> float:
    """CPU seconds of a worker process so far (all its threads). [s]"""
    return time.process_time()


def task_overhead(client, n: int = 200) -> tuple[float, float]:
    """(pipelined, one-at-a-time) seconds per empty task on the cluster. [s]"""
    client.gather(client.map(_noop, range(20), pure=False))  # warm
    t0 = time.perf_counter()
    client.gather(client.map(_noop, range(n), pure=False))
    pipelined = (time.perf_counter() - t0) / n
    lat = []
    for i in range(30):
        t0 = time.perf_counter()
        client.submit(_noop, i, pure=False).result()
        lat.append(time.perf_counter() - t0)
    return pipelined, statistics.median(lat)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=24)
    ap.add_argument("--width", type=int, default=960)
    ap.add_argument("--height", type=int, default=540)
    ap.add_argument("--record", action="store_true", help="write RESULTS.md's section")
    args = ap.parse_args(argv)

    from distributed import Client

    from marineopt.distributed import local_cluster

    from marineopt.render.renderer import prepare_frame, tile_rows
    from marineopt.render.scene import preset
    from marineopt.render.sequence import (FrameOutput, _frame_task, frame_paths, frame_times,
                                           render_frame, render_sequence)

    scene = preset("ocean").replace(render={"width": args.width, "height": args.height})
    step = 1.0 / 24.0
    times = frame_times(0.0, (args.frames - 1) * step, step)
    out = Path(tempfile.mkdtemp(prefix="bench_distributed_"))
    load0 = os.getloadavg()[0]
    try:
        # serial (the default): warm the caches with one frame first, as a user's second run
        render_frame(scene, 0.0, FrameOutput())
        c0, t0 = cpu_seconds(), time.perf_counter()
        render_sequence(scene, times, frame_paths(out / "serial" / "f_%04d.png", len(times)),
                        FrameOutput())
        serial_s, serial_cpu = time.perf_counter() - t0, cpu_seconds() - c0
        # one frame on one core (inline tiles), for the cost model
        t0, c0 = time.perf_counter(), time.process_time()
        render_frame(scene, times[1], FrameOutput(), workers=1)
        one_core_s, one_core_cpu = time.perf_counter() - t0, time.process_time() - c0

        t0 = time.perf_counter()
        with local_cluster(2) as lc, Client(lc) as client:
            start_s = time.perf_counter() - t0
            client.run(_warm, scene)  # each worker, as the serial run was warmed
            pipelined_s, latency_s = task_overhead(client)
            w0, c0, t0 = client.run(_cpu), cpu_seconds(), time.perf_counter()
            render_sequence(scene, times, frame_paths(out / "dask" / "f_%04d.png", len(times)),
                            FrameOutput(), client=client)
            dask_s = time.perf_counter() - t0
            w1 = client.run(_cpu)
            dask_cpu = sum(w1[k] - w0[k] for k in w0) + cpu_seconds() - c0
        same = all((out / "serial" / p.name).read_bytes() == p.read_bytes()
                   for p in (out / "dask").iterdir())
        n_files = len(list((out / "dask").iterdir()))
        task_in = len(pickle.dumps(((0, times[0]), scene, FrameOutput(), _frame_task)))
        png = statistics.mean(p.stat().st_size for p in (out / "dask").iterdir())
        frame = prepare_frame(scene)
        prepared = len(pickle.dumps(frame))
        rows_b = args.width * args.height * 3 * 4
        n_tiles = len(tile_rows(scene, frame.plan))
    finally:
        shutil.rmtree(out, ignore_errors=True)
    load1 = os.getloadavg()[0]

    fpm_serial = 60.0 * len(times) / serial_s
    fpm_dask = 60.0 * len(times) / dask_s
    cpu_frame = dask_cpu / len(times)  # CPU seconds per frame on the cluster, all included
    bytes_frame = task_in + png
    lines = [
        f"Date: {dt.datetime.now(dt.timezone.utc):%Y-%m-%d %H:%M} UTC. {len(times)} frames of "
        f"the ocean preset at {args.width}x{args.height}, balanced quality, 1/24 s apart. "
        f"1-min load average {load0:.1f} before, {load1:.1f} after, on "
        f"{os.cpu_count()} cores"
        + ("" if max(load0, load1) <= (os.cpu_count() or 1) + 0.5 else
           " (**other jobs shared the machine**: absolute times are noisy and slow)")
        + "; the ratios come from the same run "
        f"(`.venv/bin/python benchmarks/bench_distributed.py --record`).",
        "",
        "| run | wall [s] | frames/min | notes |",
        "|---|---:|---:|---|",
        f"| serial (`--scheduler local`, tiles on 2 forked workers) | {serial_s:.1f} | "
        f"{fpm_serial:.2f} | {serial_cpu:.0f} CPU s |",
        f"| Dask LocalCluster, 2 workers x 1 thread, a task per frame | {dask_s:.1f} | "
        f"{fpm_dask:.2f} | {dask_cpu:.0f} CPU s (workers and client); cluster start "
        f"{start_s:.1f} s (not in the wall time) |",
        "",
        f"- Bytes identical between the two runs: **{same}** ({n_files} frames).",
        "- The workers run with `marineopt.distributed.WORKER_ENVIRON` (glibc's malloc "
        "thresholds). The first recording of this benchmark (2026-12-17 02:19 UTC, load "
        "8-13) used Dask's default worker environment, MALLOC_TRIM_THRESHOLD_=65536: 14.99 "
        "CPU s per frame on the cluster against 3.48 serial, 0.29x the serial frames/min; "
        "a 320x180 frame measured alone took 1.42 CPU s with that setting and 0.44 without.",
        f"- Cluster / serial throughput: **{fpm_dask / fpm_serial:.2f}x** by wall clock; "
        f"CPU seconds per frame {serial_cpu / len(times):.2f} serial, "
        f"{dask_cpu / len(times):.2f} on the cluster (CPU time is less disturbed by the "
        "other jobs than the wall clock).",
        f"- One frame on one core (inline tiles, this process): {one_core_cpu:.2f} CPU s "
        f"({one_core_s:.2f} s wall); a frame on the cluster cost "
        f"{cpu_frame:.2f} CPU s (workers' and client's), so a task's scheduling, transfer, "
        f"file writing and the workers' own threads add {cpu_frame - one_core_cpu:+.2f} CPU s "
        "per frame.",
        f"- Task overhead (empty tasks): {1e3 * pipelined_s:.2f} ms per task pipelined "
        f"(200 tasks), {1e3 * latency_s:.2f} ms one at a time (median of 30).",
        f"- Bytes moved per frame (a task per frame): {task_in / 1e3:.1f} kB in (the pickled "
        f"scene, time and settings), {png / 1e3:.0f} kB out (the PNG), {bytes_frame / 1e3:.0f} "
        f"kB in all. The FFT surface, sky and IOP tables are built on the worker (the sky and "
        f"IOP tables once per worker process: they do not depend on time).",
        f"- One frame's tiles as tasks (`render --scheduler tcp://...` without --frames): the "
        f"prepared frame (surface, sky and IOP tables, camera) is {prepared / 1e6:.1f} MB, "
        f"scattered once to each worker; {n_tiles} tiles send back {rows_b / 1e6:.1f} MB of "
        f"float32 XYZ rows in all.",
        "",
        "Cost model, a task per frame, on N machines of this kind (2 cores each, 2 workers "
        "of 1 thread): T(F, N) = F t_task / (2N) + F b / B + T_start, with t_task the CPU "
        f"seconds a frame costs on the cluster ({cpu_frame:.2f} s here: CPU time, because the "
        "wall clock of this shared machine measures the other jobs too; an idle core gives "
        "about the same wall time), which includes the task overhead "
        f"({1e3 * pipelined_s:.2f} ms per empty task, negligible), b the bytes per frame "
        f"({bytes_frame / 1e3:.0f} kB), B = 125 MB/s (gigabit Ethernet, assumed: not measured) "
        "through the client, which alone writes files, and T_start the workers' warm-up "
        f"(about {start_s:.0f} s to start, plus the first frame's table builds). For F = 240 "
        "frames (10 s at 24 frames/s):",
        "",
        "| N machines | compute [min] | transfer [s] | frames/min |",
        "|---:|---:|---:|---:|",
    ]
    for n in (1, 2, 4, 8, 16, 32):
        compute = 240 * cpu_frame / (2 * n)
        transfer = 240 * bytes_frame / BANDWIDTH_B_S
        lines.append(f"| {n} | {compute / 60:.2f} | {transfer:.1f} | "
                     f"{60 * 240 / (compute + transfer):.0f} |")
    lines += [
        "",
        "The transfer term stays below a second per 240 frames, so the model scales with N "
        "until N reaches the frame count (one frame per worker) or the client's disk; the "
        "per-task overhead is milliseconds against seconds of rendering. Single large frames "
        "scale less well: each worker first receives the prepared frame (the MB above), which "
        "at 125 MB/s costs a fraction of a second per worker per frame.",
        "",
        "Machine:",
        "```",
        machine_summary(),
        "```",
    ]
    text = "\n".join(lines)
    print(text)
    if args.record:
        begin, end = section_markers("distributed")
        record_section("distributed", f"{begin}\n## Distributed sequences (Dask)\n\n{text}\n{end}")
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
