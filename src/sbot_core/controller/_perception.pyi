"""The types of the compiled scan loops (_perception.c)."""

import numpy as np

def runs(colours: np.ndarray, ranges: np.ndarray,
         none_colour: int) -> list[tuple[int, int, int, float]] | None: ...
def scan_bounds(ranges: np.ndarray, colours: np.ndarray) -> tuple[float, int]: ...
