/*
 * The controller's compiled scan loops: the runs of equal colour around a camera ring
 * (perception.perceive_reference) and the bounds CameraReading.validate checks (readings.py).
 *
 * Line-by-line transcriptions of the numpy definitions kept in those modules; the tests compare
 * the two bit for bit.
 */

#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "buffer_format.h"
#include "scan_runs.h"

/* The value at index i of a float32 or float64 buffer, as a double. */
static inline double
range_at(const Py_buffer *view, Py_ssize_t i)
{
    return view->itemsize == 4 ? (double)((const float *)view->buf)[i]
                               : ((const double *)view->buf)[i];
}

static int
get_ranges(PyObject *obj, Py_buffer *view)
{
    if (PyObject_GetBuffer(obj, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) {
        return -1;
    }
    const char *f = buffer_item_format(view);
    if (!((strcmp(f, "f") == 0 && view->itemsize == 4) ||
          (strcmp(f, "d") == 0 && view->itemsize == 8))) {
        PyErr_Format(PyExc_TypeError, "ranges: expected float32 or float64, got '%s'", f);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

/* scan_runs' emit for kernels_runs: append (colour, start, end, distance) to a list. */
static int
append_run(const scan_run *run, void *list)
{
    PyObject *item = Py_BuildValue("(innd)", run->colour, (Py_ssize_t)run->start,
                                   (Py_ssize_t)run->end, run->distance);
    if (item == NULL || PyList_Append(list, item) < 0) {
        Py_XDECREF(item);
        return -1;
    }
    Py_DECREF(item);
    return 0;
}

/*
 * runs(colours, ranges) -> list of (colour, start, end, distance) or None
 *
 * perception.perceive_reference: the maximal runs of equal colour around the ring, in order of
 * their first index, the run that wraps through index 0 merged into the last one (its end then
 * beyond n); distance is the run's smallest range. Runs of `none_colour` are left out. None
 * when the whole ring is one colour (the caller's special case).
 */
static PyObject *
kernels_runs(PyObject *self, PyObject *args)
{
    PyObject *o_cols, *o_ranges;
    int none_colour;
    if (!PyArg_ParseTuple(args, "OOi", &o_cols, &o_ranges, &none_colour)) {
        return NULL;
    }
    Py_buffer cols_view, ranges_view;
    if (get_buffer(o_cols, &cols_view, "B", 1, 0, "colours") < 0) {
        return NULL;
    }
    if (get_ranges(o_ranges, &ranges_view) < 0) {
        PyBuffer_Release(&cols_view);
        return NULL;
    }
    PyObject *result = NULL;
    const uint8_t *c = cols_view.buf;
    const Py_ssize_t n = cols_view.len;
    if (ranges_view.len / ranges_view.itemsize != n) {
        PyErr_SetString(PyExc_ValueError, "runs: colours and ranges differ in length");
        goto done;
    }
    result = PyList_New(0);
    if (result == NULL) {
        goto done;
    }
    const int found = scan_runs(c, ranges_view.buf, (size_t)ranges_view.itemsize, n,
                                none_colour, append_run, result);
    if (found == 1) {
        Py_SETREF(result, Py_NewRef(Py_None));   /* one colour all around */
    }
    else if (found < 0) {
        Py_CLEAR(result);
    }
done:
    PyBuffer_Release(&cols_view);
    PyBuffer_Release(&ranges_view);
    return result;
}

/*
 * scan_bounds(ranges, colours) -> (lowest range, highest colour)
 *
 * The two reductions of CameraReading.validate: np.minimum.reduce(ranges) (NaN if any range is
 * NaN) and np.maximum.reduce(colours).
 */
static PyObject *
kernels_scan_bounds(PyObject *self, PyObject *args)
{
    PyObject *o_ranges, *o_cols;
    if (!PyArg_ParseTuple(args, "OO", &o_ranges, &o_cols)) {
        return NULL;
    }
    Py_buffer ranges_view, cols_view;
    if (get_ranges(o_ranges, &ranges_view) < 0) {
        return NULL;
    }
    if (get_buffer(o_cols, &cols_view, "B", 1, 0, "colours") < 0) {
        PyBuffer_Release(&ranges_view);
        return NULL;
    }
    const Py_ssize_t n = ranges_view.len / ranges_view.itemsize;
    double lowest = n ? range_at(&ranges_view, 0) : INFINITY;
    for (Py_ssize_t i = 1; i < n && !isnan(lowest); i++) {
        const double r = range_at(&ranges_view, i);
        if (r < lowest || isnan(r)) {
            lowest = r;
        }
    }
    int highest = 0;
    const uint8_t *c = cols_view.buf;
    for (Py_ssize_t i = 0; i < cols_view.len; i++) {
        if (c[i] > highest) {
            highest = c[i];
        }
    }
    PyBuffer_Release(&ranges_view);
    PyBuffer_Release(&cols_view);
    return Py_BuildValue("(di)", lowest, highest);
}

static PyMethodDef perception_methods[] = {
    {"runs", kernels_runs, METH_VARARGS,
     "Runs of equal colour around a camera ring: (colour, start, end, distance)."},
    {"scan_bounds", kernels_scan_bounds, METH_VARARGS,
     "(smallest range, NaN if any; largest colour code) of a camera scan."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef perception_module = {
    PyModuleDef_HEAD_INIT, "_perception",
    "The controller's compiled scan loops; perception.py and readings.py are their definition "
    "(see _perception.c).", -1, perception_methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC
PyInit__perception(void)
{
    return PyModule_Create(&perception_module);
}
