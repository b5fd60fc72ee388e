/*
 * The camera's compiled inner loops: the exact ray cast of every robot's scan and the noise
 * model (camera.py).
 *
 * Each function is a line-by-line transcription of a numpy reference that stays in camera.py
 * (cast_all_reference, add_noise); the tests compare the two bit for bit. Built with
 * -ffp-contract=off: no fused multiply-add, so every product and sum is rounded as numpy rounds
 * it. Arrays come in through the buffer protocol (numpy arrays, C-contiguous), so no numpy
 * headers are needed to build this.
 */

#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "buffer_format.h"

/*
 * cast_all(poses, robot_colours, static_xyr, static_colours, r_sbot, d_camera, ray_cos, ray_sin,
 *          ranges, colours)
 *
 * camera.cast_all_reference: the exact scans of N robots. poses float64 (N, 3) x, y [m], yaw
 * [rad]; robot_colours uint8 (N,); static_xyr float64 (M, 3) x, y, radius [m]; static_colours
 * uint8 (M,); ray_cos, ray_sin float64 (n_bearings,): cos and sin of each bearing's angle;
 * outputs ranges float64 (N, n_bearings), filled with +inf where nothing is hit within
 * d_camera, and colours uint8 (N, n_bearings), NONE (0) there.
 *
 * For each (viewer, body) pair whose nearest surface point can be within d_camera (a robot never
 * sees itself), in row-major order: the body centre in the viewer's frame, its angular extent,
 * and for each bearing in it (and one more on each side) the near root of the ray-circle
 * intersection, q / (b + sqrt(b^2 - q)), free of cancellation. A bearing keeps its nearest hit;
 * on equal distances the later pair's colour wins. A viewer whose centre is inside a body sees
 * that body at 0 on every bearing.
 */
static PyObject *
kernels_cast_all(PyObject *self, PyObject *args)
{
    PyObject *o_poses, *o_rcol, *o_static, *o_scol, *o_cos, *o_sin, *o_ranges, *o_cols;
    double r_sbot, d_camera;
    if (!PyArg_ParseTuple(args, "OOOOddOOOO", &o_poses, &o_rcol, &o_static, &o_scol, &r_sbot,
                          &d_camera, &o_cos, &o_sin, &o_ranges, &o_cols)) {
        return NULL;
    }
    Py_buffer b_poses, b_rcol, b_static, b_scol, b_cos, b_sin, b_ranges, b_cols;
    Py_buffer *held[8];
    int n_held = 0;
    PyObject *result = NULL;
    GET(o_poses, &b_poses, "d", 8, 0, "poses");
    GET(o_rcol, &b_rcol, "B", 1, 0, "robot_colours");
    GET(o_static, &b_static, "d", 8, 0, "static_xyr");
    GET(o_scol, &b_scol, "B", 1, 0, "static_colours");
    GET(o_cos, &b_cos, "d", 8, 0, "ray_cos");
    GET(o_sin, &b_sin, "d", 8, 0, "ray_sin");
    GET(o_ranges, &b_ranges, "d", 8, 1, "ranges");
    GET(o_cols, &b_cols, "B", 1, 1, "colours");
    const Py_ssize_t n_robots = b_rcol.len, n_static = b_scol.len, n = b_cos.len / 8;
    if (b_poses.len / 8 != 3 * n_robots || b_static.len / 8 != 3 * n_static || n <= 0
            || b_sin.len / 8 != n
            || b_ranges.len / 8 != n * n_robots || b_cols.len != n * n_robots) {
        PyErr_SetString(PyExc_ValueError, "cast_all: inconsistent array sizes");
        goto done;
    }
    const double *poses = b_poses.buf, *stat = b_static.buf;
    const uint8_t *rcol = b_rcol.buf, *scol = b_scol.buf;
    const double *ray_cos = b_cos.buf, *ray_sin = b_sin.buf;
    double *ranges = b_ranges.buf;
    uint8_t *cols = b_cols.buf;
    const double inv_increment = (double)n / (2.0 * M_PI);

    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < n * n_robots; i++) {
        ranges[i] = INFINITY;
        cols[i] = 0;
    }
    for (Py_ssize_t v = 0; v < n_robots; v++) {
        const double vx = poses[3 * v], vy = poses[3 * v + 1];
        /* exp(-i yaw) = cos yaw - i sin yaw: rotates into the viewer's frame. */
        const double cr = cos(poses[3 * v + 2]), ci = -sin(poses[3 * v + 2]);
        double *row = ranges + v * n;
        uint8_t *row_cols = cols + v * n;
        int inside_seen = 0;
        uint8_t inside_colour = 0;
        for (Py_ssize_t j = 0; j < n_robots + n_static; j++) {
            double bx, by, radius;
            uint8_t colour;
            if (j < n_robots) {
                if (j == v) {
                    continue;                       /* a robot never sees its own body */
                }
                bx = poses[3 * j];
                by = poses[3 * j + 1];
                radius = r_sbot;
                colour = rcol[j];
            } else {
                bx = stat[3 * (j - n_robots)];
                by = stat[3 * (j - n_robots) + 1];
                radius = stat[3 * (j - n_robots) + 2];
                colour = scol[j - n_robots];
            }
            const double rx = bx - vx, ry = by - vy;
            const double reach = d_camera + radius;
            if (!(rx * rx + ry * ry <= reach * reach)) {
                continue;                           /* nearest surface beyond d_camera */
            }
            /* Rotated into the viewer's frame: (rx + i ry) * exp(-i yaw). */
            const double re = rx * cr - ry * ci, im = rx * ci + ry * cr;
            const double dist_sq = re * re + im * im;
            const double radius_sq = radius * radius;
            const double q = dist_sq - radius_sq;   /* > 0: the viewer's centre is outside */
            if (q <= 0.0) {
                inside_seen = 1;                    /* the last such body wins */
                inside_colour = colour;
                continue;
            }
            /* Angular extent: centre bearing in (-pi, pi] +- asin(r / distance) <= pi / 2. */
            const double centre = atan2(im, re);
            const double ratio = radius_sq / dist_sq;
            const double half = asin(sqrt(ratio < 1.0 ? ratio : 1.0));
            if (!(isfinite(centre) && isfinite(half))) {
                continue;       /* a pose that is not finite (camera.py refuses it) has no
                                 * bearing: floor() of NaN would index outside the scan */
            }
            int64_t k_lo = (int64_t)floor((centre - half) * inv_increment);
            int64_t count = (int64_t)floor((centre + half) * inv_increment) - k_lo + 2;
            if (count > n) {
                count = n;
            }
            k_lo += n;                              /* >= 0, so k % n is the bearing */
            for (int64_t k = k_lo; k < k_lo + count; k++) {
                const int64_t bearing = k % n;
                /* The body centre projected on the ray of this bearing [m]. */
                const double b = re * ray_cos[bearing] + im * ray_sin[bearing];
                const double disc = b * b - q;
                if (!(disc >= 0.0 && b > 0.0)) {
                    continue;                       /* the ray misses the body */
                }
                const double t = q / (b + sqrt(disc));
                if (t > d_camera) {
                    continue;
                }
                if (t <= row[bearing]) {            /* nearer, or as near and later */
                    row[bearing] = t;
                    row_cols[bearing] = colour;
                }
            }
        }
        if (inside_seen) {
            for (Py_ssize_t k = 0; k < n; k++) {
                row[k] = 0.0;
                row_cols[k] = inside_colour;
            }
        }
    }
    Py_END_ALLOW_THREADS
    result = Py_NewRef(Py_None);
done:
    while (n_held > 0) {
        PyBuffer_Release(held[--n_held]);
    }
    return result;
}

/*
 * count_seen(ranges) -> number of ranges below +inf (the bearings that see a body).
 */
static PyObject *
kernels_count_seen(PyObject *self, PyObject *args)
{
    PyObject *o_ranges;
    if (!PyArg_ParseTuple(args, "O", &o_ranges)) {
        return NULL;
    }
    Py_buffer view;
    if (get_buffer(o_ranges, &view, "d", 8, 0, "ranges") < 0) {
        return NULL;
    }
    const double *r = view.buf;
    Py_ssize_t seen = 0;
    for (Py_ssize_t i = 0; i < view.len / 8; i++) {
        seen += r[i] < INFINITY;
    }
    PyBuffer_Release(&view);
    return PyLong_FromSsize_t(seen);
}

/*
 * apply_noise(ranges, colours, u, z, colour_flip_prob, range_sigma_rel, d_camera)
 *
 * camera.add_noise_reference after its draws: u (one uniform per seen bearing, or empty) and z
 * (one standard normal per seen bearing, or empty), in row-major order of the seen bearings.
 * A bearing is misread when u < p, as one of the 3 other LED colours (an LED colour) or of the
 * 4 (the nest or prey), picked by u / p; its range becomes r (1 + sigma z), clipped to >= 0,
 * and +inf with NONE beyond d_camera. Every operation is numpy's, in numpy's order.
 */
static PyObject *
kernels_apply_noise(PyObject *self, PyObject *args)
{
    PyObject *o_ranges, *o_cols, *o_u, *o_z;
    double p, sigma, d_camera;
    int blue, white, none;
    if (!PyArg_ParseTuple(args, "OOOOdddiii", &o_ranges, &o_cols, &o_u, &o_z, &p, &sigma,
                          &d_camera, &blue, &white, &none)) {
        return NULL;
    }
    Py_buffer b_ranges, b_cols, b_u, b_z;
    Py_buffer *held[4];
    int n_held = 0;
    PyObject *result = NULL;
    GET(o_ranges, &b_ranges, "d", 8, 1, "ranges");
    GET(o_cols, &b_cols, "B", 1, 1, "colours");
    GET(o_u, &b_u, "d", 8, 0, "u");
    GET(o_z, &b_z, "d", 8, 0, "z");
    const Py_ssize_t n = b_ranges.len / 8;
    double *r = b_ranges.buf;
    uint8_t *c = b_cols.buf;
    const double *u = b_u.buf, *z = b_z.buf;
    Py_ssize_t seen = 0;
    for (Py_ssize_t i = 0; i < n; i++) {
        seen += r[i] < INFINITY;
    }
    const int flip = b_u.len > 0, jitter = b_z.len > 0;
    if (b_cols.len != n || (flip && b_u.len / 8 != seen) || (jitter && b_z.len / 8 != seen)) {
        PyErr_SetString(PyExc_ValueError, "apply_noise: one draw per seen bearing expected");
        goto done;
    }
    Py_ssize_t j = 0;
    for (Py_ssize_t i = 0; i < n; i++) {
        if (!(r[i] < INFINITY)) {
            continue;
        }
        if (flip && u[j] < p) {
            const int64_t truth = c[i];
            const int is_led = truth >= blue && truth <= white;
            const int64_t choices = is_led ? 3 : 4;
            int64_t pick = (int64_t)(u[j] / p * (double)choices);
            if (pick > choices - 1) {
                pick = choices - 1;
            }
            const int64_t index = is_led ? (truth - blue + 1 + pick) % 4 : pick;
            c[i] = (uint8_t)(blue + index);
        }
        if (jitter) {
            double noisy = r[i] * (1.0 + sigma * z[j]);
            if (!(noisy >= 0.0)) {
                noisy = isnan(noisy) ? noisy : 0.0;   /* np.maximum(noisy, 0): NaN stays */
            }
            if (noisy > d_camera) {
                noisy = INFINITY;
                c[i] = (uint8_t)none;
            }
            r[i] = noisy;
        }
        j++;
    }
    result = Py_NewRef(Py_None);
done:
    while (n_held > 0) {
        PyBuffer_Release(held[--n_held]);
    }
    return result;
}

static PyMethodDef camera_methods[] = {
    {"cast_all", kernels_cast_all, METH_VARARGS,
     "Exact camera scans of every robot: nearest hit and its colour per bearing."},
    {"count_seen", kernels_count_seen, METH_VARARGS,
     "Number of ranges below +inf."},
    {"apply_noise", kernels_apply_noise, METH_VARARGS,
     "The camera noise model, given its uniform and normal draws."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef camera_module = {
    PyModuleDef_HEAD_INIT, "_camera",
    "The camera's compiled inner loops; camera.py is their definition (see _camera.c).", -1,
    camera_methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC
PyInit__camera(void)
{
    return PyModule_Create(&camera_module);
}
