"""MP4 sequences through imageio-ffmpeg (its wheel ships the ffmpeg binary)."""

from __future__ import annotations

from pathlib import Path

import imageio_ffmpeg
import numpy as np

from tonekit.errors import ImageIOError

from ._atomic import atomic_path
from ._convert import convert_colour, to_uint


def _rgb_over_white(frames: np.ndarray) -> np.ndarray:
    c = frames.shape[-1]
    if c in (1, 2):
        rgb, alpha = np.repeat(frames[..., :1], 3, axis=-1), frames[..., 1:2] if c == 2 else None
    else:
        rgb, alpha = frames[..., :3], frames[..., 3:4] if c == 4 else None
    if alpha is not None:
        rgb = rgb * alpha + (1.0 - alpha)
    return rgb


def write_mp4(path, frames: np.ndarray, *, fps: float, colorspace: str = "srgb") -> None:
    """Write ``(F, H, W, C)`` float frames as H.264 MP4 (alpha composited over white)."""
    frames = convert_colour(frames, src=colorspace, dst="srgb")
    rgb = to_uint(_rgb_over_white(frames), 8)
    f, h, w, _ = rgb.shape
    # yuv420p needs even sizes: pad by edge replication rather than fail.
    rgb = np.pad(rgb, ((0, 0), (0, h % 2), (0, w % 2), (0, 0)), mode="edge")
    with atomic_path(path) as tmp:
        writer = imageio_ffmpeg.write_frames(
            str(tmp),
            (rgb.shape[2], rgb.shape[1]),
            fps=fps,
            codec="libx264",
            pix_fmt_out="yuv420p",
            macro_block_size=1,
            output_params=["-loglevel", "error"],
            # A fixed encoder configuration keeps output bytes reproducible.
            ffmpeg_log_level="error",
        )
        writer.send(None)
        for frame in rgb:
            writer.send(np.ascontiguousarray(frame))
        writer.close()


def read_mp4(path, *, max_pixels: int) -> np.ndarray:
    """Read an MP4 as ``(F, H, W, 3)`` float32 sRGB."""
    path = Path(path)
    if not path.is_file():
        raise ImageIOError(f"path: file not found: '{path}'")
    try:
        gen = imageio_ffmpeg.read_frames(str(path))
        meta = gen.__next__()
        w, h = meta["size"]
        frames = []
        for raw in gen:
            frames.append(np.frombuffer(raw, dtype=np.uint8).reshape(h, w, 3))
            if len(frames) * w * h > max_pixels:
                raise ImageIOError(f"path: '{path}' has more than max_pixels={max_pixels} pixels")
    except (OSError, RuntimeError, StopIteration) as exc:
        raise ImageIOError(f"path: cannot read video '{path}': {exc}") from None
    if not frames:
        raise ImageIOError(f"path: video '{path}' has no frames")
    return np.stack(frames).astype(np.float32) / 255.0
