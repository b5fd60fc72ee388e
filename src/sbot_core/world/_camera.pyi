"""The types of the camera's compiled loops (_camera.c): they fill the arrays they are given."""

import numpy as np

def cast_all(poses: np.ndarray, robot_colours: np.ndarray, static_xyr: np.ndarray,
             static_colours: np.ndarray, r_sbot: float, d_camera: float, ray_cos: np.ndarray,
             ray_sin: np.ndarray, ranges: np.ndarray, colours: np.ndarray) -> None: ...
def count_seen(ranges: np.ndarray) -> int: ...
def apply_noise(ranges: np.ndarray, colours: np.ndarray, u: np.ndarray, z: np.ndarray,
                colour_flip_prob: float, range_sigma_rel: float, d_camera: float, blue: int,
                white: int, none: int) -> None: ...
