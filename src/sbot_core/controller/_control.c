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

/* --- behaviours.py ------------------------------------------------------------------------ */

static vec2
adjust_distance(double d, double alpha, double d_desired, double d_camera)
{
    const double k = (d - d_desired) / d_camera;  /* eq. 3.1 / 3.5, docs/design.md#deviations */
    return (vec2){k * cos(alpha), k * sin(alpha)};
}

static vec2
move_perpendicular(double alpha)
{
    return (vec2){-sin(alpha), cos(alpha)};                  /* eq. 3.2 */
}

static vec2
adjust_angle(double alpha1, double alpha2)
{
    return (vec2){cos(alpha1) + cos(alpha2), sin(alpha1) + sin(alpha2)};   /* eq. 3.6 */
}

static vec2
merge(double d, double alpha, double d_camera)
{
    const double k = (d_camera - d) / d_camera;             /* eq. 3.7 */
    return (vec2){k * cos(alpha), k * sin(alpha)};
}

/* cos and sin of the last sensor directions seen (every robot has the same ones; the module
 * runs under the GIL), as behaviours._unit_vectors keeps them */
#define CACHED_SENSORS 64
static struct {
    Py_ssize_t n;
    size_t itemsize;
    unsigned char angles[CACHED_SENSORS * sizeof(double)];
    double cos_b[CACHED_SENSORS], sin_b[CACHED_SENSORS];
} unit_vectors;

/* Whether unit_vectors holds the perception's sensor directions, filling it if they fit. */
static int
cache_unit_vectors(const perception *p)
{
    if (p->n_prox > CACHED_SENSORS) {
        return 0;
    }
    const size_t bytes = (size_t)p->n_prox * p->prox_itemsize;
    if (unit_vectors.n != p->n_prox || unit_vectors.itemsize != p->prox_itemsize ||
            memcmp(unit_vectors.angles, p->prox_angles, bytes) != 0) {
        for (Py_ssize_t j = 0; j < p->n_prox; j++) {
            const double b = scan_range_at(p->prox_angles, p->prox_itemsize, j);
            unit_vectors.cos_b[j] = cos(b);
            unit_vectors.sin_b[j] = sin(b);
        }
        memcpy(unit_vectors.angles, p->prox_angles, bytes);
        unit_vectors.n = p->n_prox;
        unit_vectors.itemsize = p->prox_itemsize;
    }
    return 1;
}

/* eq. 3.3, summed in sensor order */
static vec2
avoid_collisions(const perception *p)
{
    int any = 0;
    for (Py_ssize_t j = 0; j < p->n_prox && !any; j++) {
        any = scan_range_at(p->prox_activations, p->prox_itemsize, j) != 0.0;
    }
    if (!any) {
        return ZERO;
    }
    const int cached = cache_unit_vectors(p);
    double x = 0.0, y = 0.0;
    for (Py_ssize_t j = 0; j < p->n_prox; j++) {
        const double a = scan_range_at(p->prox_activations, p->prox_itemsize, j);
        const double b = cached ? 0.0 : scan_range_at(p->prox_angles, p->prox_itemsize, j);
        x += a * (cached ? unit_vectors.cos_b[j] : cos(b));
        y += a * (cached ? unit_vectors.sin_b[j] : sin(b));
    }
    return (vec2){-x, -y};
}

/* eq. 3.12 over the perceived robots in scan order */
static vec2
adjust_distance_lost(const perception *p, double d_lost, double d_camera)
{
    double x = 0.0, y = 0.0;
    for (Py_ssize_t i = 0; i < p->n_objects; i++) {
        const object *o = &p->objects[i];
        if (is_robot_colour(o->colour)) {
            const double k = (o->distance - d_lost) / d_camera;
            x += k * cos(o->bearing);
            y += k * sin(o->bearing);
        }
    }
    return (vec2){x, y};
}

/* weighted_sum, one term at a time in the Python's order */
static void
add_term(vec2 *sum, double gain, vec2 v)
{
    sum->x += gain * v.x;
    sum->y += gain * v.y;
}

/* --- chain_choice.choose_member (Figure 3.7) ---------------------------------------------- */

static const object *
choose_member(const perception *p, int forward)
{
    if (p->n_members == 0) {
        return NULL;
    }
    if (p->n_members == 1) {
        return &p->objects[p->first_member];
    }
    /* the first two of a stable sort by distance */
    const object *first = NULL, *second = NULL;
    for (Py_ssize_t i = 0; i < p->n_objects; i++) {
        const object *o = &p->objects[i];
        if (!is_member_colour(o->colour)) {
            continue;
        }
        if (first == NULL || o->distance < first->distance) {
            second = first;
            first = o;
        }
        else if (second == NULL || o->distance < second->distance) {
            second = o;
        }
    }
    if (first->colour == second->colour) {
        return first;
    }
    const object *away, *towards;          /* leads_away(first, second) */
    if (is_successor(first->colour, second->colour) || first->colour == NEST) {
        away = second;
        towards = first;
    }
    else {
        away = first;
        towards = second;
    }
    return forward ? away : towards;
}

/* --- transitions (controller.transition) -------------------------------------------------- */

static cstate
lost(long explorer_state, const perception *p, int *condition)
{
    const int robot = sees_robot(p);                                /* conditions 5, 6 */
    *condition = robot ? COND_LOST_CHAIN : COND_LOST_ROBOTS;
    return (cstate){robot ? LOST_CHAIN : LOST_ROBOTS, WHITE, NO_COLOUR, NO_COLOUR,
                    explorer_state, 0};
}

static long
member_sub_state(long own, const perception *p, int *condition)
{
    const int next = sees(p, successor(own));                       /* conditions 7, 8 */
    *condition = next ? COND_NEXT_SEEN : COND_NEXT_NOT_SEEN;
    return next ? CHAIN_MEMBER_NOT_LAST : CHAIN_MEMBER_LAST;
}

static cstate
explorer_transition(const cstate *s, const perception *p, double u, const cparams *q,
                    int *condition)
{
    if (p->n_members == 0) {
        return lost(s->state, p, condition);                        /* conditions 5, 6 */
    }
    long explorer = s->state;
    *condition = COND_NONE;
    if (explorer == BACKWARD_EXPLORER && sees(p, NEST)) {
        explorer = FORWARD_EXPLORER;                                /* condition 9 */
        *condition = COND_NEST_SEEN;
    }
    long joining = s->joining;
    const object *target = NULL;
    if (joining != NO_COLOUR) {
        target = closest(p, joining);
        if (target == NULL) {
            joining = NO_COLOUR;                                    /* out of sight: abandon */
        }
    }
    else if (explorer == FORWARD_EXPLORER && p->n_members == 1 && u < q->p_expl_to_chain) {
        target = &p->objects[p->first_member];                      /* condition 1 */
        joining = target->colour;
    }
    if (target != NULL && target->distance >= q->d_chain) {
        if (p->n_members == 1) {             /* condition 1 still holds: light up */
            const long own = successor(target->colour);             /* _become_member */
            int ignored;
            *condition = COND_JOINED;
            return (cstate){member_sub_state(own, p, &ignored), own, target->colour,
                            NO_COLOUR, FORWARD_EXPLORER, 0};
        }
        joining = NO_COLOUR;                 /* another member in view: give the join up */
    }
    return (cstate){explorer, WHITE, NO_COLOUR, joining, FORWARD_EXPLORER, 0};
}

/* controller.merge_releases: condition 3 */
static int
merge_releases(const cstate *s, const perception *p, const cparams *q)
{
    const object *counterpart = closest_sighted(p, s->colour);
    if (counterpart == NULL || counterpart->distance - q->r_sbot >= q->d_merge) {
        return 0;
    }
    const object *predecessor = closest_sighted(p, s->prev_colour);
    if (predecessor == NULL) {
        return 0;
    }
    return normalise_angle(counterpart->bearing - predecessor->bearing) < 0.0;
}

/* controller.linked_to_chain: condition 10's count (not in the source) */
static int
linked_to_chain(const cstate *s, const perception *p)
{
    const object *predecessor = closest_sighted(p, s->prev_colour);
    if (predecessor == NULL) {
        return 0;
    }
    const object *following = closest_sighted(p, successor(s->colour));
    return following == NULL ||
           fabs(normalise_angle(following->bearing - predecessor->bearing)) >= FOLD_ANGLE;
}

/* controller.only_predecessor_seen: condition 2's perception part */
static int
only_predecessor_seen(const cstate *s, const perception *p)
{
    if (!sees(p, s->prev_colour)) {
        return 0;
    }
    for (long c = 0; c < N_COLOURS; c++) {
        if (sees(p, c) && c != s->prev_colour && c != NEST) {
            return 0;
        }
    }
    return 1;
}

static cstate
member_transition(const cstate *s, const perception *p, double u, const cparams *q,
                  int *condition)
{
    static const cstate released = {BACKWARD_EXPLORER, WHITE, NO_COLOUR, NO_COLOUR,
                                    FORWARD_EXPLORER, 0};
    const long unseen = linked_to_chain(s, p) ? 0 : s->unlinked_steps + 1;
    if (!sees(p, PREY)) {
        if (merge_releases(s, p, q)) {
            *condition = COND_MERGED;                               /* condition 3 */
            return released;
        }
        if (only_predecessor_seen(s, p) && u < q->p_chain_to_expl) {
            *condition = COND_LEFT;                                 /* condition 2 */
            return released;
        }
        if ((double)unseen >= q->orphan_steps) {
            *condition = COND_LINK_LOST;                     /* not in the source */
            return released;
        }
    }
    cstate next = *s;
    next.state = member_sub_state(s->colour, p, condition);         /* conditions 7, 8 */
    next.unlinked_steps = unseen;
    if (next.state == s->state) {
        *condition = COND_NONE;
    }
    return next;
}

static cstate
transition(const cstate *s, const perception *p, double u, const cparams *q, int *condition)
{
    if (is_member(s->state)) {
        return member_transition(s, p, u, q, condition);
    }
    if (is_lost(s->state)) {
        if (p->n_members > 0) {                                     /* condition 4 */
            *condition = COND_CHAIN_SEEN;
            return (cstate){s->before_lost, WHITE, NO_COLOUR, NO_COLOUR, FORWARD_EXPLORER, 0};
        }
        const cstate next = lost(s->before_lost, p, condition);     /* conditions 5, 6 */
        if (next.state == s->state) {
            *condition = COND_NONE;
        }
        return next;
    }
    return explorer_transition(s, p, u, q, condition);
}

/* --- behaviours of the new state (controller.motion_vector) ------------------------------- */

static vec2
member_vector(const cstate *s, const perception *p, const cparams *q)
{
    if (q->strategy == 0.0) {
        return ZERO;                                                /* static */
    }
    const object *predecessor = closest(p, s->prev_colour);
    if (predecessor == NULL) {
        return ZERO;
    }
    vec2 sum = ZERO;
    add_term(&sum, q->g_ad, adjust_distance(predecessor->distance, predecessor->bearing,
                                            q->d_chain, q->d_camera));   /* eq. 3.5 */
    add_term(&sum, q->g_ac, avoid_collisions(p));                         /* eq. 3.3 */
    const object *counterpart = closest(p, s->colour);
    if (counterpart != NULL) {
        add_term(&sum, q->g_merge, merge(counterpart->distance, counterpart->bearing,
                                         q->d_camera));                   /* eq. 3.7 */
    }
    if (s->state == CHAIN_MEMBER_NOT_LAST) {
        const object *following = closest(p, successor(s->colour));
        if (following != NULL) {
            add_term(&sum, q->g_al, adjust_angle(predecessor->bearing,
                                                 following->bearing));   /* eq. 3.6, 3.9, 3.11 */
        }
    }
    else if (q->strategy == 2.0 && !sees(p, WHITE)) {
        add_term(&sum, q->g_mp_moving, move_perpendicular(predecessor->bearing));  /* 3.10 */
    }
    return sum;                                                     /* eq. 3.8-3.11 */
}

static vec2
motion_vector(const cstate *s, const perception *p, const cparams *q)
{
    if (is_member(s->state)) {
        return member_vector(s, p, q);
    }
    if (s->state == LOST_ROBOTS) {
        return ZERO;
    }
    const vec2 f_ac = avoid_collisions(p);                          /* eq. 3.3 */
    vec2 sum = ZERO;
    if (s->state == LOST_CHAIN) {
        add_term(&sum, q->g_ad, adjust_distance_lost(p, q->d_lost, q->d_camera));  /* 3.12 */
        add_term(&sum, q->g_ac, f_ac);
        return sum;
    }
    if (s->joining != NO_COLOUR) {
        const object *target = closest(p, s->joining);
        if (target != NULL) {
            add_term(&sum, q->g_ad, adjust_distance(target->distance, target->bearing,
                                                    q->d_chain + JOIN_MARGIN, q->d_camera));
            add_term(&sum, q->g_ac, f_ac);
            return sum;
        }
    }
    const object *chosen = choose_member(p, s->state == FORWARD_EXPLORER);   /* Figure 3.7 */
    if (chosen == NULL) {
        add_term(&sum, q->g_ac, f_ac);
        return sum;
    }
    add_term(&sum, q->g_ad, adjust_distance(chosen->distance, chosen->bearing, q->d_expl,
                                            q->d_camera));           /* eq. 3.1 */
    add_term(&sum, q->g_mp, move_perpendicular(chosen->bearing));   /* eq. 3.2 */
    add_term(&sum, q->g_ac, f_ac);                                  /* eq. 3.4 */
    return sum;
}

/* --- motor.motor_control (3.4.3.4) -------------------------------------------------------- */

static void
motor_control(vec2 f, double v_max, double *left_out, double *right_out)
{
    if (!isfinite(f.x) || !isfinite(f.y) || (f.x == 0.0 && f.y == 0.0)) {
        *left_out = *right_out = 0.0;
        return;
    }
    double alpha = atan2(f.y, f.x);
    if (alpha < 0.0) {
        alpha += TWO_PI;
        if (alpha >= TWO_PI) {
            alpha = 0.0;
        }
    }
    double m = 1.0;
    if (!(fabs(f.x) >= 1.0 || fabs(f.y) >= 1.0)) {
        const double magnitude = sqrt(f.x * f.x + f.y * f.y);
        m = 1.0 < magnitude ? 1.0 : magnitude;
    }
    double left, right;
    if (alpha < 0.5 * PI) {
        left = cos(2.0 * alpha);
        right = 1.0;
    }
    else if (alpha < PI) {
        left = cos(2.0 * alpha - PI);
        right = -1.0;
    }
    else if (alpha < 1.5 * PI) {
        left = -1.0;
        right = -cos(2.0 * alpha);
    }
    else {
        left = 1.0;
        right = -cos(2.0 * alpha - PI);
    }
    *left_out = (double)(float)(m * left * v_max);    /* float32, as WheelSpeeds */
    *right_out = (double)(float)(m * right * v_max);
}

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
