"""Coordinates per target model: the 0–999 grid (Qwen3-VL) or pixels of the smart_resize'd image
(Qwen2.5-VL), always derived from the executed pixel action so both map back to it."""

from __future__ import annotations

import math
from typing import Any

from openmobile_core.ui.actions import Action

# Qwen2.5-VL's image processor: sides are multiples of 28 and the area stays within these bounds.
FACTOR = 28
MIN_PIXELS = 56 * 56
MAX_PIXELS = 16384 * 28 * 28  # 12,845,056


def smart_resize(
    height: int, width: int, factor: int = FACTOR, min_pixels: int = MIN_PIXELS, max_pixels: int = MAX_PIXELS
) -> tuple[int, int]:
    """(height, width) Qwen2.5-VL resizes an image to (the transformers rule, re-derived)."""
    if min(height, width) <= 0:
        raise ValueError(f"image size must be positive, got {width}x{height}")
    if max(height, width) / min(height, width) > 200:
        raise ValueError(f"aspect ratio of {width}x{height} is over 200")
    h_bar = max(factor, round(height / factor) * factor)
    w_bar = max(factor, round(width / factor) * factor)
    if h_bar * w_bar > max_pixels:
        beta = math.sqrt((height * width) / max_pixels)
        h_bar = max(factor, math.floor(height / beta / factor) * factor)
        w_bar = max(factor, math.floor(width / beta / factor) * factor)
    elif h_bar * w_bar < min_pixels:
        beta = math.sqrt(min_pixels / (height * width))
        h_bar = math.ceil(height * beta / factor) * factor
        w_bar = math.ceil(width * beta / factor) * factor
    return h_bar, w_bar


def resized_size(size: tuple[int, int]) -> tuple[int, int]:
    """(width, height) of a ``size`` (width, height) screenshot after smart_resize."""
    h, w = smart_resize(size[1], size[0])
    return (w, h)


def to_resized(pixel: tuple[int, int], size: tuple[int, int], resized: tuple[int, int]) -> list[int]:
    """A screen pixel in the resized image, for the executor rule ``x = x_r / w_r * w``."""
    return [min(resized[i] - 1, round(pixel[i] * resized[i] / size[i])) for i in (0, 1)]


def from_resized(
    point: tuple[int, int], size: tuple[int, int], resized: tuple[int, int]
) -> tuple[float, float]:
    """The screen pixel a Qwen2.5-VL coordinate names (the executor's rule)."""
    return (point[0] / resized[0] * size[0], point[1] / resized[1] * size[1])


def pixel_arguments(action: Action, size: tuple[int, int]) -> dict[str, Any]:
    """``action``'s mobile_use arguments with coordinates in screen pixels (the executed action)."""
    args = action.arguments()
    if action.coordinate is not None:
        args["coordinate"] = list(action.pixel(size))
    if action.coordinate2 is not None:
        args["coordinate2"] = list(action.pixel2(size))
    return args


def qwen25_arguments(action: Action, size: tuple[int, int]) -> dict[str, Any]:
    """``action``'s arguments with coordinates in the smart_resize'd image of a ``size`` screen."""
    resized = resized_size(size)
    args = action.arguments()
    if action.coordinate is not None:
        args["coordinate"] = to_resized(action.pixel(size), size, resized)
    if action.coordinate2 is not None:
        args["coordinate2"] = to_resized(action.pixel2(size), size, resized)
    return args
