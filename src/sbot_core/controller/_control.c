/*
 * The whole control step of one robot, compiled (docs/performance.md): input checks, perception,
 * transitions (conditions 1-9), behaviours (eq. 3.1-3.12) and the motor function (3.4.3.4).
 *
 * The definition is the Python: readings.CameraReading/ProximityReading.validate,
 * perception.perceive, controller.control_step with behaviours.py, chain_choice.py and
 * motor.py. This file follows it statement by statement, in the same floating-point
 * operations in the same order (libm's cos, sin, atan2, sqrt and remainder, as Python's math
 * module calls them), built with -ffp-contract=off, and the tests compare the two bit for bit
 * over random scenes and whole trials. The Python stays the reference and handles whatever
 * this declines (returns None for): malformed input (to raise its error) and arrays of other
 * element types.
 *
 * One translation unit in five files, each beside the Python it transcribes: this one (the
 * types, perception and the module function), control_behaviours.h, control_transitions.h,
 * control_motion.h and control_readings.h.
 */

#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "buffer_format.h"
#include "scan_runs.h"

/* states.State */
enum { FORWARD_EXPLORER, BACKWARD_EXPLORER, CHAIN_MEMBER_LAST, CHAIN_MEMBER_NOT_LAST,
       LOST_CHAIN, LOST_ROBOTS };
/* states.Condition */
enum { COND_NONE, COND_JOINED, COND_LEFT, COND_MERGED, COND_CHAIN_SEEN, COND_LOST_CHAIN,
       COND_LOST_ROBOTS, COND_NEXT_SEEN, COND_NEXT_NOT_SEEN, COND_NEST_SEEN,
       COND_LINK_LOST };
/* colours */
enum { NONE, BLUE, GREEN, RED, WHITE, NEST, PREY, N_COLOURS };
#define NO_COLOUR (-1)           /* Python's None for prev_colour and joining */

static const double TWO_PI = 2.0 * 3.141592653589793;
static const double PI = 3.141592653589793;
#define JOIN_MARGIN 0.01         /* controller.JOIN_MARGIN [m] */
#define SIGHTING_WIDTH 2         /* perception.SIGHTING_WIDTH [bearings] */
#define FOLD_ANGLE (0.5 * 3.141592653589793)   /* controller.FOLD_ANGLE [rad] */

/* controller.ControllerState, None as NO_COLOUR */
typedef struct {
    long state, colour, prev_colour, joining, before_lost, unlinked_steps;
} cstate;
#define STATE_FIELDS 6

/* params.ControllerParams in the order of controller.packed_params; PARAMETERS below names
 * them, and the Python checks the names at import */
typedef struct {
    double strategy;             /* 0 static, 1 aligning, 2 moving (params.STRATEGIES) */
    double p_expl_to_chain, p_chain_to_expl, r_sbot, d_camera, d_chain, d_expl, d_lost,
           d_merge, v_max, g_ad, g_mp, g_mp_moving, g_ac, g_al, g_merge;
    double orphan_steps;         /* ControllerParams.orphan_steps: t_orphan [steps] */
} cparams;

typedef struct { double x, y; } vec2;
static const vec2 ZERO = {0.0, 0.0};

typedef struct {
    int colour;
    double distance;             /* [m] */
    double bearing;              /* [rad] in (-pi, pi] */
} object;

/* perception.Perception: the objects in scan order, the nearest of each colour, members. */
typedef struct {
    object *objects;
    Py_ssize_t n_objects;
    Py_ssize_t nearest[N_COLOURS];   /* index of the nearest object of each colour, or -1 */
    Py_ssize_t nearest_sighted[N_COLOURS];   /* the same of the sightings (SIGHTING_WIDTH) */
    Py_ssize_t n_members;
    Py_ssize_t first_member;
    const void *prox_angles, *prox_activations;
    size_t prox_itemsize;
    Py_ssize_t n_prox;
    /* for _objects */
    Py_ssize_t n;
    double half_n, angle_min, increment;
} perception;

static int is_member_colour(long c) { return c == NEST || c == BLUE || c == GREEN || c == RED; }
static int is_robot_colour(long c) { return c == BLUE || c == GREEN || c == RED || c == WHITE; }
static int is_member(long s) { return s == CHAIN_MEMBER_LAST || s == CHAIN_MEMBER_NOT_LAST; }
static int is_lost(long s) { return s == LOST_CHAIN || s == LOST_ROBOTS; }

/* colours.successor (defined for member colours only, which is all the callers pass) */
static long
successor(long c)
{
    switch (c) {
    case NEST: return BLUE;
    case BLUE: return GREEN;
    case GREEN: return RED;
    case RED: return BLUE;
    default: return NO_COLOUR;
    }
}

static int is_successor(long first, long second)
{
    return successor(first) != NO_COLOUR && successor(first) == second;
}

static const object *
closest(const perception *p, long colour)
{
    if (colour < 0 || colour >= N_COLOURS || p->nearest[colour] < 0) {
        return NULL;
    }
    return &p->objects[p->nearest[colour]];
}

static int sees(const perception *p, long colour) { return closest(p, colour) != NULL; }

/* perception.Perception.closest_sighted */
static const object *
closest_sighted(const perception *p, long colour)
{
    if (colour < 0 || colour >= N_COLOURS || p->nearest_sighted[colour] < 0) {
        return NULL;
    }
    return &p->objects[p->nearest_sighted[colour]];
}

static int
sees_robot(const perception *p)
{
    return sees(p, BLUE) || sees(p, GREEN) || sees(p, RED) || sees(p, WHITE);
}

/* perception.normalise_angle */
static double
normalise_angle(double angle)
{
    const double wrapped = remainder(angle, TWO_PI);
    return wrapped <= -PI ? PI : wrapped;
}

/* One perceived object, its bearing already in (-pi, pi]: Perception.__post_init__'s indexes */
static void
store_object(perception *p, int colour, double distance, double bearing, Py_ssize_t length)
{
    const Py_ssize_t i = p->n_objects++;
    p->objects[i] = (object){colour, distance, bearing};
    const Py_ssize_t best = p->nearest[colour];
    if (best < 0 || distance < p->objects[best].distance) {
        p->nearest[colour] = i;
    }
    if (length >= SIGHTING_WIDTH) {
        const Py_ssize_t sighted = p->nearest_sighted[colour];
        if (sighted < 0 || distance < p->objects[sighted].distance) {
            p->nearest_sighted[colour] = i;
        }
    }
    if (is_member_colour(colour)) {
        if (p->n_members++ == 0) {
            p->first_member = i;
        }
    }
}

/* scan_runs' emit: perception._objects for one run */
static int
add_object(const scan_run *run, void *context)
{
    perception *p = context;
    const Py_ssize_t length = run->end - run->start;
    double centre = (double)run->start + 0.5 * (double)(length - 1);
    if (centre > p->half_n) {
        centre -= (double)p->n;
    }
    double bearing = p->angle_min + centre * p->increment;
    if (bearing > PI || bearing <= -PI) {
        bearing = normalise_angle(bearing);
    }
    store_object(p, run->colour, run->distance, bearing, length);
    return 0;
}

/* perception.perceive_reference's ring of one colour all around: nothing for NONE, otherwise
 * one object as wide as the ring at the bearing of its nearest point (np.argmin: the first of
 * equal ranges; the ranges are valid, so no NaN) */
static void
add_whole_ring(perception *p, int colour, const void *ranges, size_t itemsize)
{
    if (colour == NONE) {
        return;
    }
    Py_ssize_t k = 0;
    double nearest = scan_range_at(ranges, itemsize, 0);
    for (Py_ssize_t i = 1; i < p->n; i++) {
        const double r = scan_range_at(ranges, itemsize, i);
        if (r < nearest) {
            nearest = r;
            k = i;
        }
    }
    const double signed_k = (double)k > p->half_n ? (double)(k - p->n) : (double)k;
    store_object(p, colour, nearest, normalise_angle(p->angle_min + signed_k * p->increment),
                 p->n);
}

#include "control_behaviours.h"
#include "control_transitions.h"
#include "control_motion.h"
#include "control_readings.h"

/* --- the module function ------------------------------------------------------------------ */

static int
unpack_state(PyObject *obj, cstate *s)
{
    if (!PyTuple_CheckExact(obj) || PyTuple_GET_SIZE(obj) != STATE_FIELDS) {
        PyErr_SetString(PyExc_TypeError, "state: expected a tuple of 6 ints");
        return -1;
    }
    long *fields[STATE_FIELDS] = {&s->state, &s->colour, &s->prev_colour, &s->joining,
                                  &s->before_lost, &s->unlinked_steps};
    for (int i = 0; i < STATE_FIELDS; i++) {
        *fields[i] = PyLong_AsLong(PyTuple_GET_ITEM(obj, i));
        if (*fields[i] == -1 && PyErr_Occurred()) {
            return -1;
        }
    }
    return 0;
}

#define STACK_OBJECTS 256

/*
 * step(state, ranges, colours, angle_min, angle_increment, range_max, expected_increment,
 *      prox_angles, prox_activations, u, params) -> (state, left, right, condition) or None
 *
 * state: controller.packed_state (state, colour, prev_colour, joining, before_lost,
 * unlinked_steps), -1 for None; the same object comes back when the step
 * leaves it unchanged. params: the 17 float64 of controller.packed_params as bytes. condition: the
 * states.Condition of the step's transition. u: this step's uniform draw, used only when the step
 * is taken. left, right [m/s] already rounded to float32. None: the Python must take this step.
 */
static PyObject *
control_step(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 11) {
        PyErr_SetString(PyExc_TypeError, "step: expected 11 arguments");
        return NULL;
    }
    cstate s;
    if (unpack_state(args[0], &s) < 0) {
        return NULL;
    }
    if (!PyBytes_CheckExact(args[10]) || PyBytes_GET_SIZE(args[10]) != sizeof(cparams)) {
        PyErr_SetString(PyExc_TypeError, "params: expected the bytes of 17 float64");
        return NULL;
    }
    cparams q;
    memcpy(&q, PyBytes_AS_STRING(args[10]), sizeof q);
    double angle_min, increment, range_max, expected_increment, u;
    if (!as_double(args[3], &angle_min) || !as_double(args[4], &increment) ||
            !as_double(args[5], &range_max) || !as_double(args[6], &expected_increment) ||
            !as_double(args[9], &u)) {
        Py_RETURN_NONE;
    }
    Py_buffer views[4];
    int held = 0;
    PyObject *result = NULL;
    object stack_objects[STACK_OBJECTS];
    object *objects = stack_objects;
    const int wants_bytes[4] = {0, 1, 0, 0};
    PyObject *arrays[4] = {args[1], args[2], args[7], args[8]};
    for (; held < 4; held++) {
        if (!get_array(arrays[held], &views[held], wants_bytes[held])) {
            goto decline;
        }
    }
    const Py_buffer *ranges = &views[0], *cols = &views[1];
    if (!camera_valid(ranges, cols, angle_min, increment, range_max, expected_increment) ||
            !proximity_valid(&views[2], &views[3])) {
        goto decline;
    }
    const Py_ssize_t n = ranges->shape[0];
    if (n > STACK_OBJECTS) {
        objects = malloc((size_t)n * sizeof *objects);
        if (objects == NULL) {
            PyErr_NoMemory();
            goto done;
        }
    }
    perception p = {.objects = objects, .prox_angles = views[2].buf,
                    .prox_activations = views[3].buf,
                    .prox_itemsize = (size_t)views[2].itemsize, .n_prox = views[2].shape[0],
                    .n = n, .half_n = 0.5 * (double)n, .angle_min = angle_min,
                    .increment = increment};
    for (int c = 0; c < N_COLOURS; c++) {
        p.nearest[c] = -1;
        p.nearest_sighted[c] = -1;
    }
    if (scan_runs(cols->buf, ranges->buf, (size_t)ranges->itemsize, n, NONE, add_object,
                  &p) == 1) {
        add_whole_ring(&p, ((const uint8_t *)cols->buf)[0], ranges->buf,
                       (size_t)ranges->itemsize);
    }
    int condition = COND_NONE;
    const cstate next = transition(&s, &p, u, &q, &condition);
    double left, right;
    motor_control(motion_vector(&next, &p, &q), q.v_max, &left, &right);
    PyObject *state_obj;
    if (memcmp(&next, &s, sizeof s) == 0) {
        state_obj = Py_NewRef(args[0]);
    }
    else {
        state_obj = Py_BuildValue("(llllll)", next.state, next.colour, next.prev_colour,
                                  next.joining, next.before_lost, next.unlinked_steps);
        if (state_obj == NULL) {
            goto done;
        }
    }
    result = Py_BuildValue("(Nddi)", state_obj, left, right, condition);
    goto done;
decline:
    result = Py_NewRef(Py_None);
done:
    if (objects != stack_objects) {
        free(objects);
    }
    for (int i = 0; i < held; i++) {
        PyBuffer_Release(&views[i]);
    }
    return result;
}

static PyMethodDef control_methods[] = {
    {"step", (PyCFunction)(void (*)(void))control_step, METH_FASTCALL,
     "One control step of one robot: (state, left, right, condition), or None for the Python "
     "to take."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef control_module = {
    PyModuleDef_HEAD_INIT, "_control",
    "The compiled control step; controller.py is its definition (see _control.c).", -1,
    control_methods, NULL, NULL, NULL, NULL,
};

/* The values this file shares with the Python, exported so the Python can check them at
 * import (controller.controller): a stale build cannot run with other constants. */
static const char *const PARAMETERS[] = {
    "strategy", "p_expl_to_chain", "p_chain_to_expl", "r_sbot", "d_camera", "d_chain",
    "d_expl", "d_lost", "d_merge", "v_max", "g_ad", "g_mp", "g_mp_moving", "g_ac", "g_al",
    "g_merge", "orphan_steps"};

static int
add_constants(PyObject *m)
{
    static const struct { const char *name; long value; } ints[] = {
        {"FORWARD_EXPLORER", FORWARD_EXPLORER}, {"BACKWARD_EXPLORER", BACKWARD_EXPLORER},
        {"CHAIN_MEMBER_LAST", CHAIN_MEMBER_LAST},
        {"CHAIN_MEMBER_NOT_LAST", CHAIN_MEMBER_NOT_LAST}, {"LOST_CHAIN", LOST_CHAIN},
        {"LOST_ROBOTS", LOST_ROBOTS},
        {"COND_NONE", COND_NONE}, {"COND_JOINED", COND_JOINED}, {"COND_LEFT", COND_LEFT},
        {"COND_MERGED", COND_MERGED}, {"COND_CHAIN_SEEN", COND_CHAIN_SEEN},
        {"COND_LOST_CHAIN", COND_LOST_CHAIN}, {"COND_LOST_ROBOTS", COND_LOST_ROBOTS},
        {"COND_NEXT_SEEN", COND_NEXT_SEEN}, {"COND_NEXT_NOT_SEEN", COND_NEXT_NOT_SEEN},
        {"COND_NEST_SEEN", COND_NEST_SEEN}, {"COND_LINK_LOST", COND_LINK_LOST},
        {"NONE", NONE}, {"BLUE", BLUE}, {"GREEN", GREEN}, {"RED", RED}, {"WHITE", WHITE},
        {"NEST", NEST}, {"PREY", PREY}, {"NO_COLOUR", NO_COLOUR},
        {"SIGHTING_WIDTH", SIGHTING_WIDTH}, {"STATE_FIELDS", STATE_FIELDS},
    };
    for (size_t i = 0; i < sizeof ints / sizeof ints[0]; i++) {
        if (PyModule_AddIntConstant(m, ints[i].name, ints[i].value) < 0) {
            return -1;
        }
    }
    if (PyModule_AddObject(m, "JOIN_MARGIN", PyFloat_FromDouble(JOIN_MARGIN)) < 0 ||
            PyModule_AddObject(m, "FOLD_ANGLE", PyFloat_FromDouble(FOLD_ANGLE)) < 0) {
        return -1;
    }
    const Py_ssize_t n = (Py_ssize_t)(sizeof PARAMETERS / sizeof PARAMETERS[0]);
    PyObject *names = PyTuple_New(n);
    if (names == NULL) {
        return -1;
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *name = PyUnicode_FromString(PARAMETERS[i]);
        if (name == NULL) {
            Py_DECREF(names);
            return -1;
        }
        PyTuple_SET_ITEM(names, i, name);
    }
    return PyModule_AddObject(m, "PARAMETERS", names);
}

PyMODINIT_FUNC
PyInit__control(void)
{
    PyObject *m = PyModule_Create(&control_module);
    if (m != NULL && add_constants(m) < 0) {
        Py_CLEAR(m);
    }
    return m;
}
