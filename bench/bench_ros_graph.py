"""ROS-graph trial speed and memory (docs/performance.md#ros-graph-trials, targets 2 and 5),
side by side with the bare graph.

    python bench/bench_ros_graph.py                 # 10 robots, then 20 and 50
    python bench/bench_ros_graph.py --robots 10 --steps 600

For each robot count it runs, in the same process and one after the other:
- the real lock-stepped trial (simulator, one controller process per robot, recorder), and
- the bare baseline: the same processes and topics, lock-stepped, with trivial payloads and no
  work (bench/baseline_nodes.py), through the same manager, start-up protocol and recorder.
The stepping rate is measured on /sim/swarm_state from step 20 on (start-up excluded), as
simulated seconds per wall second. Peak resident memory is the sum over all the trial's
processes (manager included), sampled while it runs. The real trial's score is checked against
the headless run of the same seed, so a fast wrong answer cannot pass.
"""

import argparse
import math
from pathlib import Path
import shutil
import sys
import tempfile
import time

import psutil

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / 'src'))

from experiment_manager.graph import (  # noqa: E402
    ProcessSpec, run_ros_trial, TrialFailed, TrialGraph)
from experiment_manager.graph.processes import CONTROLLER, SIM  # noqa: E402
from sbot_core.experiments.headless import run_headless  # noqa: E402
from sbot_core.experiments.trial_spec import TrialSpec  # noqa: E402

BASELINE = REPO / 'bench' / 'baseline_nodes.py'
RATE_TARGET = 10.0         # [x real time], 10 robots
RATIO_TARGET = 0.4         # real / bare
MEMORY_TARGET = 2 * 1024   # [MiB], 10 robots, all processes together


def start_radius(robots: int, r_min: float = 0.179) -> float:
    """r_init [m] with the start density of 10 robots within 0.5 m (as bench_headless.py):
    50 robots do not fit into 0.5 m."""
    return 0.5 if robots <= 10 else math.sqrt(robots * (0.5 ** 2 - r_min ** 2) / 10 + r_min ** 2)


class BareGraph(TrialGraph):
    """The real graph's recorder; the baseline's sim and controllers."""

    def sim(self, spec: TrialSpec) -> ProcessSpec:
        return ProcessSpec('sim', SIM, None, sys.executable, arguments=(
            BASELINE, 'sim', '--robots', spec.robots, '--steps', spec.steps))

    def controllers(self, spec: TrialSpec, files) -> list[ProcessSpec]:
        return [ProcessSpec(f'controller_{i}', CONTROLLER, None, sys.executable,
                            arguments=(BASELINE, 'controller', '--ns', f'/sbot_{i}'),
                            robots=(i,)) for i in range(spec.robots)]


class Meter:
    """Progress callback: step times for the rate, and the processes' resident memory."""

    def __init__(self) -> None:
        self.times = {}
        self.peak_rss = 0
        self._me = psutil.Process()

    def __call__(self, step: int, steps: int, score) -> None:
        self.times[step] = time.perf_counter()
        if step % 25 == 0:
            rss = 0
            for proc in [self._me] + self._me.children(recursive=True):
                try:
                    rss += proc.memory_info().rss
                except psutil.Error:
                    pass
            self.peak_rss = max(self.peak_rss, rss)

    def rate(self, t_control: float = 0.1, skip: int = 20) -> float:
        """Simulated seconds per wall second after the first `skip` steps."""
        steps = sorted(self.times)
        first, last = steps[min(skip, len(steps) - 1)], steps[-1]
        wall = self.times[last] - self.times[first]
        return (last - first) * t_control / wall if wall > 0 else float('nan')


def settle(wait_s: float = 10.0) -> None:
    """Let the last graph's processes release their shared-memory ports before the next graph
    starts (run_ros_trial then removes what dead ones left): with 50 processes a new one taking
    a port still held by a dying one could hang in Fast DDS 2.14 (docs/performance.md)."""
    time.sleep(wait_s)


def row(robots: int, name: str, meter: Meter) -> None:
    print(f'{robots:>6} {name:>6} {meter.rate():>12.2f} {meter.rate() * 10:>8.1f} '
          f'{meter.peak_rss / 2**20:>13.0f}', flush=True)


def measure(spec: TrialSpec, graph: TrialGraph | None, workdir: Path, label: str):
    meter = Meter()
    result = run_ros_trial(spec, workdir / f'{label}_{spec.robots}', progress=meter,
                           graph=graph)
    return meter, result


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--robots', type=int, nargs='*', default=[10, 20, 50])
    parser.add_argument('--steps', type=int, default=600, help='control steps per trial')
    parser.add_argument('--seed', type=int, default=3)
    parser.add_argument('--workdir', type=Path,
                        help='keep the bags and logs here (default: a temporary directory, '
                        'removed unless a trial failed)')
    args = parser.parse_args()
    print(f'{"robots":>6} {"graph":>6} {"x real time":>12} {"steps/s":>8} {"peak RSS MiB":>13}')
    if args.workdir is not None:
        args.workdir.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix='bench_ros_', dir=args.workdir))
    ok, trial_failed = run_all(args, tmp)
    if trial_failed:
        print(f'bags and logs kept in {tmp}')
    elif args.workdir is None:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0 if ok else 1


def run_all(args: argparse.Namespace, tmp: Path) -> tuple[bool, bool]:
    """Every robot count's real and bare graph, printing as they go: (every check passed,
    some trial failed)."""
    ok, trial_failed = True, False
    for k, robots in enumerate(args.robots):
        if k:
            settle()
        spec = TrialSpec(strategy='moving', robots=robots, prey_distance=2.7,
                         seed=args.seed, duration=args.steps * 0.1,
                         p_expl_to_chain=0.01, p_chain_to_expl=0.01,
                         r_init=start_radius(robots))
        try:
            real, result = measure(spec, None, Path(tmp), 'real')
        except TrialFailed as exc:
            print(f'{robots:>6}   real  failed: {exc}')
            ok, trial_failed = False, True
            continue
        row(robots, 'real', real)
        same = result.score == run_headless(spec).score
        faults = f', {result.faults} robot-steps without a command' if result.faults else ''
        print(f'{robots:>6} score equals headless: {same}{faults}')
        ok &= same
        settle()
        try:
            bare, _ = measure(spec, BareGraph(), Path(tmp), 'bare')
        except TrialFailed as exc:
            print(f'{robots:>6}   bare  failed: {exc}')
            ok, trial_failed = False, True
            continue
        row(robots, 'bare', bare)
        ratio = real.rate() / bare.rate()
        print(f'{robots:>6} ratio real/bare {ratio:.2f}')
        if robots == 10:
            checks = [(f'10 robots >= {RATE_TARGET:.0f}x real time', real.rate() >=
                       RATE_TARGET),
                      (f'real/bare >= {RATIO_TARGET}', ratio >= RATIO_TARGET),
                      (f'peak RSS <= {MEMORY_TARGET} MiB',
                       real.peak_rss / 2**20 <= MEMORY_TARGET)]
            for text, passed in checks:
                print(f'   {"PASS" if passed else "FAIL"}  {text}')
                ok &= passed
    return ok, trial_failed


if __name__ == '__main__':
    sys.exit(main())
