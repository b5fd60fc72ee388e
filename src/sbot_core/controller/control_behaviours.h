/*
 * Part of _control.c, the compiled control step: behaviours.py and chain_choice.py: eq. 3.1-3.12 and Figure 3.7.
 *
 * Not a stand-alone header: _control.c includes it once, after its types (cstate, cparams,
 * vec2, object, perception) and the perception helpers, so that the whole step stays one
 * translation unit built with the same flags (-ffp-contract=off), statement by statement equal
 * to the Python it transcribes (see the top of _control.c).
 */

#ifndef SBOT_CONTROL_BEHAVIOURS_H
#define SBOT_CONTROL_BEHAVIOURS_H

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

#endif  /* SBOT_CONTROL_BEHAVIOURS_H */
