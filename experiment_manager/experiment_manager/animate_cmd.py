"""`experiment animate BAG OUT`: a trial as a GIF (Pillow) or MP4 (ffmpeg).

    experiment animate bags/t7 t7.gif                       # a frame every 20 steps (2 s)
    experiment animate bags/t7 t7.mp4 --every 5 --fps 25    # needs ffmpeg on PATH

Frames are the bag's /sim/swarm_state at steps 0, N, 2N, ... (N = --every) and its last step,
drawn as `experiment trial --picture` draws a trial's end (picture.draw_trial): robots in their
LED colours with heading, nest and prey with their camera range, the chain graph's edges, and
each robot's recent track (--trail seconds). The title gives the time, the score of that step
(chains, max. distance, prey found) and how many robots show each LED colour and, when the bag
has the robots' /status topics, are in each controller state. The axes do not move: they hold
the whole trial.
"""

import argparse
import math
import os
from pathlib import Path
import shutil
import sys

import numpy as np

_STATE_SHORT = ('fwd', 'bwd', 'last', 'not last', 'lost chain', 'lost robots')


class AnimateError(RuntimeError):
    pass


def frame_indices(count: int, every: int) -> list[int]:
    """Indices of the frames among `count` messages: 0, every, 2 every, ..., and the last."""
    if count <= 0:
        return []
    indices = list(range(0, count, every))
    if indices[-1] != count - 1:
        indices.append(count - 1)
    return indices


def _title_lines(series, i: int, score, states) -> str:
    from sbot_core import colours as C
    from sbot_core.experiments.scoring import ScoringParams
    t = float(series.steps[i]) * ScoringParams.from_mapping(series.spec).t_control
    first = (f't = {t:.1f} s (step {int(series.steps[i])})   chains {score.chains}   '
             f'max. distance {score.max_distance:.2f} m')
    if series.has_prey[i]:
        first += '   prey found' if score.prey_reached else '   prey not found'
    led = series.colours[i]
    counts = [f'{name} {int(np.sum(led == code))}' for code, name in
              ((C.BLUE, 'blue'), (C.GREEN, 'green'), (C.RED, 'red'), (C.WHITE, 'white'))]
    lines = [first, 'LEDs: ' + ', '.join(counts)]
    if states is not None:
        known = states[i][states[i] != 255]
        lines.append('states: ' + ', '.join(f'{name} {int(np.sum(known == k))}'
                                            for k, name in enumerate(_STATE_SHORT)))
    return '\n'.join(lines)


def _spec_title(series) -> str:
    spec = series.spec or {}
    parts = []
    if spec.get('strategy'):
        parts.append(str(spec['strategy']))
    parts.append(f'{series.robot_count} s-bots')
    if series.trial_has_prey:
        prey = series.prey[series.has_prey][0]
        parts.append(f'prey at {math.hypot(*(prey - series.nest[0])):.2f} m')
    for key, label in (('p_expl_to_chain', 'P_e→c'), ('p_chain_to_expl', 'P_c→e'),
                       ('seed', 'seed')):
        if key in spec:
            parts.append(f'{label} {spec[key]}')
    return f'{Path(series.path).name}: ' + ', '.join(parts)


def _limits(series) -> tuple:
    points = [series.positions.reshape(-1, 2), series.nest.reshape(-1, 2)]
    if series.trial_has_prey:
        points.append(series.prey[series.has_prey].reshape(-1, 2))
    allp = np.concatenate(points)
    lo, hi = allp.min(axis=0) - 0.4, allp.max(axis=0) + 0.4
    centre, half = (lo + hi) / 2, max(hi - lo) / 2   # square, so the frame never changes shape
    return (centre[0] - half, centre[0] + half), (centre[1] - half, centre[1] + half)


def main(args: argparse.Namespace) -> int:
    out = Path(args.out)
    kind = out.suffix.lower()
    if kind not in ('.gif', '.mp4'):
        print(f'experiment animate: {out}: the output must end in .gif or .mp4',
              file=sys.stderr)
        return 2
    if args.every < 1 or args.fps < 1:
        print('experiment animate: --every and --fps must be >= 1', file=sys.stderr)
        return 2
    if kind == '.mp4' and not _ffmpeg():
        print('experiment animate: MP4 needs ffmpeg, which is not on PATH here; install it '
              '(e.g. apt-get install ffmpeg) or write a .gif', file=sys.stderr)
        return 2
    from sbot_core.bags.errors import BagError
    from sbot_core.bags.series import read_statuses, read_swarm_states
    try:
        series = read_swarm_states(args.bag)
        found = read_statuses(args.bag, series)
        states = None if found is None else found[0]
    except BagError as exc:
        print(f'experiment animate: {exc}', file=sys.stderr)
        return 2
    frames = frame_indices(len(series), args.every)
    count = animate(series, states, frames, out, fps=args.fps,
                    trail=getattr(args, 'trail', 30.0))
    print(f'{out}: {count} frames ({len(series)} steps, every {args.every}), '
          f'{count / args.fps:.1f} s at {args.fps} fps')
    return 0


def _ffmpeg() -> str | None:
    import matplotlib
    configured = matplotlib.rcParams.get('animation.ffmpeg_path', 'ffmpeg')
    return shutil.which(configured) or shutil.which('ffmpeg')


def animate(series, states, frames: list, out: Path, fps: int = 15, trail: float = 30.0,
            progress: bool = True) -> int:
    """Draw `frames` (indices into the series) and write them to `out` (.gif or .mp4)."""
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    import matplotlib.pyplot as plt
    from sbot_core.experiments.scoring import score_step, ScoringParams
    from tqdm import tqdm

    from experiment_manager.picture import draw_trial, legend_handles

    params = ScoringParams.from_mapping(series.spec)
    trail_steps = None if trail < 0 else int(round(trail / params.t_control))
    xlim, ylim = _limits(series)
    fig, ax = plt.subplots(figsize=(6.4, 7.0), dpi=100)
    fig.subplots_adjust(left=0.11, right=0.97, bottom=0.13, top=0.83)
    fig.legend(handles=legend_handles(), loc='lower center', ncol=4, fontsize=7,
               frameon=False)
    heading = _spec_title(series)
    out.parent.mkdir(parents=True, exist_ok=True)
    bar = tqdm(total=len(frames), unit='frame', file=sys.stderr, disable=not progress,
               dynamic_ncols=True, mininterval=0.5, desc=out.name)

    def draw(i: int) -> None:
        ax.clear()
        lo = 0 if trail_steps is None else max(0, i - trail_steps)
        prey = tuple(series.prey[i]) if series.has_prey[i] else None
        nest = tuple(series.nest[i])
        draw_trial(ax, series.positions[lo:i + 1], series.yaws[lo:i + 1],
                   series.colours[lo:i + 1], nest, prey, r_sbot=params.r_sbot,
                   r_nest=params.r_nest, r_prey=params.r_prey, d_camera=params.d_camera,
                   tracks=trail_steps != 0, step=-1)
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        score = score_step(series.positions[i], series.colours[i], nest, prey, params)
        ax.set_title(_title_lines(series, i, score, states), fontsize=8.5, loc='left')
        fig.suptitle(heading, fontsize=9, x=0.02, ha='left')

    try:
        if out.suffix.lower() == '.mp4':
            from matplotlib.animation import FFMpegWriter
            writer = FFMpegWriter(fps=fps, codec='h264', extra_args=['-pix_fmt', 'yuv420p'])
            tmp = out.with_name(f'.{out.stem}.partial{out.suffix}')
            with writer.saving(fig, str(tmp), dpi=100):
                for i in frames:
                    draw(i)
                    writer.grab_frame()
                    bar.update(1)
            os.replace(tmp, out)
            return len(frames)
        from PIL import Image
        images = []
        for i in frames:
            draw(i)
            canvas = fig.canvas
            assert isinstance(canvas, FigureCanvasAgg)      # matplotlib.use('Agg') above
            canvas.draw()
            rgb = np.asarray(canvas.buffer_rgba())[:, :, :3]
            # one palette per frame (GIF allows it); median cut keeps the exact colours of the
            # bodies (the LED colours), 1 byte per pixel
            images.append(Image.fromarray(rgb).quantize(
                colors=255, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE))
            bar.update(1)
        tmp = out.with_name(f'.{out.stem}.partial{out.suffix}')
        images[0].save(tmp, format='GIF', save_all=True, append_images=images[1:],
                       duration=max(20, round(1000 / fps)), loop=0, optimize=False)
        os.replace(tmp, out)
        return len(images)
    finally:
        bar.close()
        plt.close(fig)
