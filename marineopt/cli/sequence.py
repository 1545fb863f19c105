"""``marineopt render --frames``: the sequence front end (parse, call the library, report)."""

from __future__ import annotations

import importlib.util
import time
from pathlib import Path

import click

from marineopt.cli._common import OneLineError, echo_json, progress_enabled
from marineopt.cli._scheduler import scheduler_client


def render_frames(scene, times, *, out: str, fps: float | None, bit_depth: int,
                  ev100: float | None, key: float | None, tonemap_method: str, scheduler: str,
                  overwrite: bool, quiet: bool, as_json: bool) -> None:
    """Render ``scene`` at ``times`` [s] into the files (or the video) ``out`` names."""
    from marineopt._io import check_writable
    from marineopt.render.image import output_format
    from marineopt.render.sequence import (VIDEO_SUFFIXES, FrameOutput, frame_paths,
                                           remove_frame_dir, render_sequence, video_frame_dir,
                                           write_video)

    video = Path(out).suffix.lower() in VIDEO_SUFFIXES
    if video:
        if bit_depth != 8:
            raise click.UsageError("a video is made of 8-bit frames: leave out --bit-depth 16")
        if importlib.util.find_spec("imageio_ffmpeg") is None:
            raise OneLineError(f"--out {out}: a video needs imageio-ffmpeg: pip install -e "
                               "'.[video]' (the optional extra 'video')")
        w, h = scene.render.width, scene.render.height
        if w % 2 or h % 2:
            raise click.UsageError(f"--out {out}: a video (yuv420p, what players read) needs an "
                                   f"even width and height; got {w}x{h}")
        check_writable(out, overwrite=overwrite, parents=True)
        fmt, pattern = "png", video_frame_dir(out) / "frame_%06d.png"
    else:
        if fps is not None:
            raise click.UsageError(f"--fps applies to a video --out ({', '.join(VIDEO_SUFFIXES)})")
        fmt, pattern = output_format(out, bit_depth), out
    paths = frame_paths(pattern, len(times))
    output = FrameOutput(fmt, ev100, key, tonemap_method)

    bar = None
    if progress_enabled(quiet or as_json):
        from tqdm import tqdm

        bar = tqdm(total=len(times), unit="frame", desc="frames",
                   file=click.get_text_stream("stderr"))
    t0 = time.perf_counter()
    try:
        with scheduler_client(scheduler) as client:
            records = render_sequence(scene, times, paths, output, overwrite=overwrite,
                                      client=client,
                                      on_frame=(lambda r: bar.update(1)) if bar else None)
    finally:
        if bar is not None:
            bar.close()
    rate = None
    if video:
        step = float(times[1] - times[0]) if len(times) > 1 else 1.0
        rate = fps if fps is not None else 1.0 / step
        write_video(paths, out, fps=rate, overwrite=overwrite)
        remove_frame_dir(out)
    seconds = time.perf_counter() - t0
    written = sum(r.status == "written" for r in records)
    skipped = len(records) - written
    if as_json:
        echo_json({
            "scene": scene.name, "output": str(out), "format": "video" if video else fmt,
            "width_px": scene.render.width, "height_px": scene.render.height,
            "scheduler": scheduler, "frames_written": written, "frames_skipped": skipped,
            "seconds_total": seconds, "fps": rate,
            "frames": [{"frame": r.frame, "time_s": r.time_s,
                        "file": None if video else r.path, "status": r.status,
                        **{k: v for k, v in r.stats.items()}} for r in records]})
        return
    done = f", {skipped} already complete" if skipped else ""
    what = (f"{out} ({len(records)} frames at {rate:g} frames/s" if video
            else f"{written} frame(s) to {out} ({fmt}{done}")
    click.echo(f"wrote {what}, {scene.render.width}x{scene.render.height}, scene {scene.name}, "
               f"{seconds:.1f} s)", err=True)
