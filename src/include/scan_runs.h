/*
 * The runs of equal colour around a camera ring (docs/design.md#geometry), shared by
 * _kernels.runs and
 * the compiled control step (_control.c). perception.perceive_reference is the definition.
 */

#ifndef SBOT_CORE_SCAN_RUNS_H
#define SBOT_CORE_SCAN_RUNS_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

typedef struct {
    int colour;
    ptrdiff_t start;      /* [bearing index] of the run's first bearing */
    ptrdiff_t end;        /* one past its last; beyond n for the run that wraps through 0 */
    double distance;      /* [m] the run's smallest range (NaN if any is NaN, as np.minimum) */
} scan_run;

/* ranges[i] of float32 (itemsize 4) or float64 ranges, as a double. */
static inline double
scan_range_at(const void *ranges, size_t itemsize, ptrdiff_t i)
{
    return itemsize == 4 ? (double)((const float *)ranges)[i] : ((const double *)ranges)[i];
}

/*
 * Find the maximal runs of n colours c and their ranges, in order of their first index, the
 * run that wraps through index 0 merged into the last one. Runs of `none_colour` are left
 * out. Calls emit(run, context) per run; a negative result (an error) stops the scan and is
 * returned. Returns 1 when the whole ring is one colour (nothing emitted: the callers' special
 * case), otherwise 0.
 */
static inline int
scan_runs(const uint8_t *c, const void *ranges, size_t itemsize, ptrdiff_t n, int none_colour,
          int (*emit)(const scan_run *, void *), void *context)
{
    if (n == 0) {
        return 0;
    }
    /* First start after index 0: a run that begins at 0 (and is not a continuation of the
     * last bearing's run) starts there. */
    ptrdiff_t first = 0;
    if (c[0] == c[n - 1]) {
        first = 1;
        while (first < n && c[first] == c[first - 1]) {
            first++;
        }
        if (first == n) {
            return 1;
        }
    }
    /* indices run from first to first + n - 1 < 2 n: one subtraction wraps them */
#define SCAN_RING(i) ((i) < n ? (i) : (i) - n)
    ptrdiff_t start = first;
    while (start < first + n) {
        const uint8_t colour = c[SCAN_RING(start)];
        double lowest = scan_range_at(ranges, itemsize, SCAN_RING(start));
        ptrdiff_t end = start + 1;
        while (end < first + n && c[SCAN_RING(end)] == colour) {
            const double r = scan_range_at(ranges, itemsize, SCAN_RING(end));
            if (r < lowest || isnan(r)) {
                lowest = r;               /* np.minimum: a NaN wins */
            }
            end++;
        }
        if (colour != none_colour) {
            const scan_run run = {colour, start, end, lowest};
            const int error = emit(&run, context);
            if (error < 0) {
                return error;
            }
        }
        start = end;
    }
#undef SCAN_RING
    return 0;
}

#endif
