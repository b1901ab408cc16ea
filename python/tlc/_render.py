"""Frames of tlc's worlds drawn with numpy alone: the world on top (a ``WORLD`` × ``WORLD``
square), below it one bar per automaton (children first, the root last) with a cell per state,
the current one dark (green once the root accepted, red when the episode failed).

Nothing here needs a font: the legend is text-free. A bar's marker, at its left, takes the
colour of the region of the same name (the particle world's R1, R2, R3, a grid predicate),
black for the root, grey otherwise.
"""

from __future__ import annotations

from typing import Any, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

Color = Tuple[int, int, int]
Frame = npt.NDArray[np.uint8]

#: The side of the world's square, in pixels.
WORLD = 400
_PAD = 8
_ROW = 12
_GAP = 6

#: Region colours, by predicate or region index (matplotlib's tab10).
PALETTE: List[Color] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
]
BACKGROUND: Color = (250, 250, 250)
GRID_LINE: Color = (215, 215, 215)
AGENT: Color = (20, 20, 20)
TRAIL: Color = (90, 90, 90)
IDLE: Color = (222, 222, 222)
CURRENT: Color = (40, 40, 40)
ACCEPTED: Color = (0, 176, 80)
FAILED: Color = (230, 0, 0)
NEUTRAL: Color = (160, 160, 160)


def tint(color: Color, amount: float) -> Color:
    """``color`` mixed with white: ``amount`` 1 is the colour, 0 white."""
    r, g, b = (int(round(255 - (255 - c) * amount)) for c in color)
    return (r, g, b)


def frame_shape(automata: int) -> Tuple[int, int, int]:
    """The shape of a frame with ``automata`` bars below the world."""
    return (WORLD + _PAD + automata * (_ROW + _GAP) - _GAP + _PAD, WORLD, 3)


class Canvas:
    """An RGB image and a few filled shapes, in pixel coordinates (x right, y down)."""

    def __init__(self, shape: Tuple[int, int, int]) -> None:
        self.img: Frame = np.empty(shape, dtype=np.uint8)
        self.img[...] = BACKGROUND

    def rect(self, x0: float, y0: float, x1: float, y1: float, color: Color) -> None:
        h, w = self.img.shape[:2]
        a, b = max(0, int(round(x0))), min(w, int(round(x1)))
        c, d = max(0, int(round(y0))), min(h, int(round(y1)))
        if a < b and c < d:
            self.img[c:d, a:b] = color

    def _distance(
        self, cx: float, cy: float, r: float
    ) -> Tuple[slice, slice, npt.NDArray[np.float64]]:
        """The window around a disc and each of its pixel centres' distance to (cx, cy)."""
        h, w = self.img.shape[:2]
        y0, y1 = max(0, int(cy - r - 1)), min(h, int(cy + r + 2))
        x0, x1 = max(0, int(cx - r - 1)), min(w, int(cx + r + 2))
        dy = np.arange(y0, y1, dtype=np.float64)[:, None] + 0.5 - cy
        dx = np.arange(x0, x1, dtype=np.float64)[None, :] + 0.5 - cx
        return slice(y0, y1), slice(x0, x1), np.sqrt(dx * dx + dy * dy)

    def disc(self, cx: float, cy: float, r: float, color: Color) -> None:
        ys, xs, d = self._distance(cx, cy, r)
        self.img[ys, xs][d <= r] = color

    def ring(self, cx: float, cy: float, r: float, width: float, color: Color) -> None:
        ys, xs, d = self._distance(cx, cy, r)
        self.img[ys, xs][(d <= r) & (d >= r - width)] = color

    def polyline(self, points: Sequence[Tuple[float, float]], width: float, color: Color) -> None:
        """A path through ``points``, ``width`` pixels wide: a round brush stamped every pixel
        along it."""
        if not points:
            return
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        dots = [pts[:1]]
        for p, q in zip(pts[:-1], pts[1:]):
            n = max(1, int(np.ceil(np.hypot(*(q - p)))))
            dots.append(p + (q - p) * (np.arange(1, n + 1)[:, None] / n))
        at = np.floor(np.concatenate(dots)).astype(np.int64)
        r = width / 2
        k = int(np.ceil(r))
        h, w = self.img.shape[:2]
        for oy in range(-k, k + 1):
            for ox in range(-k, k + 1):
                if ox * ox + oy * oy > r * r:
                    continue
                x, y = at[:, 0] + ox, at[:, 1] + oy
                inside = (x >= 0) & (x < w) & (y >= 0) & (y < h)
                self.img[y[inside], x[inside]] = color


def legend(
    canvas: Canvas,
    sizes: Sequence[int],
    states: Sequence[int],
    markers: Sequence[Color],
    outcome: Optional[bool],
) -> None:
    """The automata's bars: one row per automaton, a cell per state, the current one dark.
    ``outcome`` colours the root's current state: True accepted, False failed, None running."""
    left = _PAD + _ROW + _GAP
    width = WORLD - left - _PAD
    for i, (n, s) in enumerate(zip(sizes, states)):
        y0 = WORLD + _PAD + i * (_ROW + _GAP)
        canvas.rect(_PAD, y0, _PAD + _ROW, y0 + _ROW, markers[i])
        for k in range(n):
            x0 = left + width * k / n
            x1 = left + width * (k + 1) / n
            color = IDLE
            if k == s:
                color = CURRENT
                if i == len(sizes) - 1 and outcome is not None:
                    color = ACCEPTED if outcome else FAILED
            # a pixel between cells while they are at least 4 wide
            gap = 1 if width / n >= 4 else 0
            canvas.rect(x0, y0, max(x0 + 1, x1 - gap), y0 + _ROW, color)


def markers(task_names: Sequence[str], regions: Sequence[str]) -> List[Color]:
    """Each bar's marker: the colour of the region named like its task, black for the root."""
    out = []
    for i, name in enumerate(task_names):
        if i == len(task_names) - 1:
            out.append(AGENT)
        elif name in regions:
            out.append(PALETTE[list(regions).index(name) % len(PALETTE)])
        else:
            out.append(NEUTRAL)
    return out


def grid_frame(
    size: int,
    regions: Sequence[Tuple[str, Sequence[bool]]],
    trail: Sequence[Tuple[float, float]],
    sizes: Sequence[int],
    states: Sequence[int],
    task_names: Sequence[str],
    outcome: Optional[bool],
) -> Frame:
    """A frame of the grid: each predicate's cells in its colour (mixed where they overlap),
    the trail through the cells' centres, the agent, the automata."""
    canvas = Canvas(frame_shape(len(sizes)))
    step = WORLD / size
    colors = np.asarray(
        [tint(PALETTE[i % len(PALETTE)], 0.55) for i in range(len(regions))], dtype=np.float64
    )
    held = np.asarray([cells for _, cells in regions], dtype=bool)
    held = held.reshape(len(regions), size * size)
    for c in range(size * size):
        which = held[:, c]
        if which.any():
            x, y = c % size, c // size
            r, g, b = (int(v) for v in colors[which].mean(axis=0).round())
            row = size - 1 - y
            canvas.rect(x * step, row * step, (x + 1) * step, (row + 1) * step, (r, g, b))
    for k in range(size + 1):
        canvas.rect(k * step - 0.5, 0, k * step + 0.5, WORLD, GRID_LINE)
        canvas.rect(0, k * step - 0.5, WORLD, k * step + 0.5, GRID_LINE)

    def centre(cell: Tuple[float, float]) -> Tuple[float, float]:
        return ((cell[0] + 0.5) * step, (size - 1 - cell[1] + 0.5) * step)

    canvas.polyline([centre(c) for c in trail], max(2.0, step / 8), TRAIL)
    if trail:
        ax, ay = centre(trail[-1])
        canvas.disc(ax, ay, step * 0.3, AGENT)
    legend(canvas, sizes, states, markers(task_names, [n for n, _ in regions]), outcome)
    return canvas.img


def particle_frame(
    regions: Sequence[Sequence[float]],
    sub_regions: Sequence[Sequence[float]],
    region_of: Sequence[int],
    region_radius: float,
    th: float,
    trail: Sequence[Tuple[float, float]],
    sizes: Sequence[int],
    states: Sequence[int],
    task_names: Sequence[str],
    outcome: Optional[bool],
) -> Frame:
    """A frame of the particle world ([−1, 1]², y up): the regions as light discs, their
    sub-regions (radius ``th``) in the region's colour, the trail, the agent, the automata."""
    canvas = Canvas(frame_shape(len(sizes)))
    scale = WORLD / 2.0

    def px(p: Sequence[float]) -> Tuple[float, float]:
        return ((float(p[0]) + 1.0) * scale, (1.0 - float(p[1])) * scale)

    for i, c in enumerate(regions):
        x, y = px(c)
        canvas.disc(x, y, region_radius * scale, tint(PALETTE[i % len(PALETTE)], 0.15))
    for k, c in enumerate(sub_regions):
        x, y = px(c)
        color = PALETTE[region_of[k] % len(PALETTE)]
        canvas.disc(x, y, th * scale, tint(color, 0.5))
        canvas.ring(x, y, th * scale, 2.0, color)
    canvas.polyline([px(p) for p in trail], 2.0, TRAIL)
    if trail:
        x, y = px(trail[-1])
        canvas.disc(x, y, 6.0, AGENT)
    names = [f"R{i + 1}" for i in range(len(regions))]
    legend(canvas, sizes, states, markers(task_names, names), outcome)
    return canvas.img


class HumanWindow:
    """A pygame window showing frames at ``fps``."""

    def __init__(self, title: str, fps: float) -> None:
        self._pygame: Any = require_pygame()
        self._title = title
        self._fps = fps
        self._screen: Any = None
        self._clock: Any = None

    def show(self, frame: Frame) -> None:
        pg = self._pygame
        if self._screen is None:
            pg.init()
            pg.display.init()
            pg.display.set_caption(self._title)
            self._screen = pg.display.set_mode((frame.shape[1], frame.shape[0]))
            self._clock = pg.time.Clock()
        surface = pg.surfarray.make_surface(np.transpose(frame, (1, 0, 2)))
        self._screen.blit(surface, (0, 0))
        pg.event.pump()
        pg.display.flip()
        self._clock.tick(self._fps)

    def close(self) -> None:
        if self._screen is not None:
            self._pygame.display.quit()
            self._pygame.quit()
            self._screen = None


def require_pygame() -> Any:
    """pygame, or a clear error: ``render_mode="human"`` draws in a pygame window."""
    try:
        import pygame  # type: ignore[import-not-found, unused-ignore]
    except ImportError as e:
        from gymnasium.error import DependencyNotInstalled

        raise DependencyNotInstalled(
            'render_mode="human" opens a pygame window: pip install pygame '
            '(render_mode="rgb_array" needs only numpy)'
        ) from e
    return pygame


def check_mode(mode: Optional[str], modes: Sequence[str]) -> None:
    """An error unless ``mode`` is None or one of ``modes``."""
    if mode is not None and mode not in modes:
        from ._tlc import UsageError

        raise UsageError(
            f"error: render_mode={mode!r}: use one of {', '.join(repr(m) for m in modes)} or None"
        )

