"""Every random number of a trial derives from the trial's one seed (docs/design.md#determinism).

A trial seed (a non-negative int) is the entropy of a numpy SeedSequence. Each consumer gets its
own child sequence, identified by a fixed spawn key, so the streams are statistically independent
and adding draws to one never shifts another:

| spawn key             | stream                                    |
|-----------------------|-------------------------------------------|
| (0,)                  | robot placement (positions, headings)     |
| (1,)                  | prey direction                            |
| (2,)                  | sensor noise (camera, then proximity)     |
| (3, robot_index)      | seed of robot robot_index's controller    |

`SeedSequence(entropy=seed, spawn_key=(k,))` equals `SeedSequence(seed).spawn(k + 1)[k]`, so the
streams can be rebuilt with plain numpy. Generators are PCG64, named explicitly so that a change
of numpy's default bit generator cannot change a recorded trial.
"""

import numpy as np

STREAM_PLACEMENT = 0
STREAM_PREY = 1
STREAM_SENSOR_NOISE = 2
STREAM_CONTROLLER = 3

#: Controller seeds fit a ROS int64 parameter: 63 bits, never negative.
CONTROLLER_SEED_BITS = 63


def _check_seed(seed: int) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f'a trial seed must be a non-negative integer, not {seed!r}')
    return int(seed)


def seed_sequence(trial_seed: int, *spawn_key: int) -> np.random.SeedSequence:
    """The child sequence of `trial_seed` with the given spawn key (see the module table)."""
    return np.random.SeedSequence(entropy=_check_seed(trial_seed), spawn_key=tuple(spawn_key))


def generator(trial_seed: int, *spawn_key: int) -> np.random.Generator:
    return np.random.Generator(np.random.PCG64(seed_sequence(trial_seed, *spawn_key)))


def placement_rng(trial_seed: int) -> np.random.Generator:
    """Stream for the robots' start positions and headings."""
    return generator(trial_seed, STREAM_PLACEMENT)


def prey_rng(trial_seed: int) -> np.random.Generator:
    """Stream for the prey's direction from the nest."""
    return generator(trial_seed, STREAM_PREY)


def sensor_noise_rng(trial_seed: int) -> np.random.Generator:
    """Stream for the camera and proximity noise of the whole simulated world."""
    return generator(trial_seed, STREAM_SENSOR_NOISE)


def controller_seed(trial_seed: int, robot_index: int) -> int:
    """Seed of robot `robot_index`'s controller: a 63-bit int, usable as a ROS int parameter."""
    if isinstance(robot_index, bool) or not isinstance(robot_index, (int, np.integer)) \
            or robot_index < 0:
        raise ValueError(f'robot_index must be a non-negative integer, not {robot_index!r}')
    ss = seed_sequence(trial_seed, STREAM_CONTROLLER, int(robot_index))
    word = int(ss.generate_state(1, np.uint64)[0])
    return word >> (64 - CONTROLLER_SEED_BITS)
