/*
 * Part of _control.c, the compiled control step: readings.py: the input checks (validate).
 *
 * Not a stand-alone header: _control.c includes it once, after its types (cstate, cparams,
 * vec2, object, perception) and the perception helpers, so that the whole step stays one
 * translation unit built with the same flags (-ffp-contract=off), statement by statement equal
 * to the Python it transcribes (see the top of _control.c).
 */

#ifndef SBOT_CONTROL_READINGS_H
#define SBOT_CONTROL_READINGS_H

/* --- input checks (readings' validate) ---------------------------------------------------- */

/* math.isclose(a, b, rel_tol, abs_tol) for finite b */
static int
is_close(double a, double b, double rel_tol, double abs_tol)
{
    if (a == b) {
        return 1;
    }
    if (isinf(a) || isinf(b)) {
        return 0;
    }
    const double diff = fabs(b - a);
    return diff <= fabs(rel_tol * b) || diff <= fabs(rel_tol * a) || diff <= abs_tol;
}

/* A 1-D C-contiguous buffer of float32 or float64 (ranges, angles, activations) or of uint8
 * (colours); 0 when obj is something else (the Python then decides). */
static int
get_array(PyObject *obj, Py_buffer *view, int want_bytes)
{
    if (PyObject_GetBuffer(obj, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) {
        PyErr_Clear();
        return 0;
    }
    const char *f = buffer_item_format(view);
    int ok = view->ndim == 1 && f[1] == '\0';
    if (want_bytes) {
        ok = ok && f[0] == 'B' && view->itemsize == 1;
    }
    else {
        ok = ok && ((f[0] == 'f' && view->itemsize == 4) || (f[0] == 'd' && view->itemsize == 8));
    }
    if (!ok) {
        PyBuffer_Release(view);
    }
    return ok;
}

static int
as_double(PyObject *obj, double *out)
{
    *out = PyFloat_AsDouble(obj);
    if (*out == -1.0 && PyErr_Occurred()) {
        PyErr_Clear();
        return 0;
    }
    return 1;
}

static int
camera_valid(const Py_buffer *ranges, const Py_buffer *cols, double angle_min,
             double increment, double range_max, double expected_increment)
{
    const Py_ssize_t n = ranges->shape[0];
    if (n == 0 || cols->shape[0] != n) {
        return 0;
    }
    if (!isfinite(increment) || !is_close(increment, expected_increment, 1e-4, 1e-7)) {
        return 0;
    }
    if (fabs((double)n * increment - 2.0 * PI) > 1e-3) {
        return 0;
    }
    if (!isfinite(angle_min) || !isfinite(range_max) || range_max <= 0.0) {
        return 0;
    }
    const uint8_t *c = cols->buf;
    for (Py_ssize_t i = 0; i < n; i++) {
        const double r = scan_range_at(ranges->buf, (size_t)ranges->itemsize, i);
        if (!(r >= 0.0) || c[i] > PREY) {
            return 0;
        }
    }
    return 1;
}

static int
proximity_valid(const Py_buffer *angles, const Py_buffer *activations)
{
    const Py_ssize_t m = angles->shape[0];
    if (m == 0 || activations->shape[0] != m || angles->itemsize != activations->itemsize) {
        return 0;
    }
    for (Py_ssize_t j = 0; j < m; j++) {
        const double a = scan_range_at(activations->buf, (size_t)activations->itemsize, j);
        if (!isfinite(scan_range_at(angles->buf, (size_t)angles->itemsize, j)) ||
                !(a >= 0.0 && a <= 1.0)) {
            return 0;
        }
    }
    return 1;
}

#endif  /* SBOT_CONTROL_READINGS_H */
