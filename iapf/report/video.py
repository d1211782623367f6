"""Encoding an animation's frames: a GIF through Pillow, an MP4 through ffmpeg."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio_v2
import numpy as np
from numpy.typing import NDArray

from iapf.core.outfile import open_binary_output


def write_gif(path: Path, images: NDArray[np.uint8], fps: float) -> Path:
    """An endlessly looping GIF of ``images`` (F, H, W, 3) at ``fps`` frames a second.

    One 255-colour palette, made from the middle frame, serves every frame: a
    palette per frame (imageio's default through Pillow) costs forty times as much,
    and a plot has few colours. Pillow, imageio's GIF backend, does the encoding.
    """
    from PIL import Image

    palette = Image.fromarray(images[len(images) // 2]).quantize(
        colors=255, method=Image.Quantize.MEDIANCUT
    )
    frames = [
        Image.fromarray(a).quantize(palette=palette, dither=Image.Dither.NONE) for a in images
    ]
    with open_binary_output(path) as handle:
        frames[0].save(
            handle,
            format="GIF",
            save_all=True,
            append_images=frames[1:],
            duration=1000.0 / fps,
            loop=0,
        )
    return path


def write_mp4(path: Path, images: NDArray[np.uint8], fps: float) -> None:
    """``path`` as an H.264 MP4 of ``images`` through ffmpeg."""
    imageio_v2.mimwrite(
        path,
        list(images),
        format="FFMPEG",
        fps=fps,
        codec="libx264",
        pixelformat="yuv420p",
        macro_block_size=16,
        ffmpeg_log_level="error",
    )
