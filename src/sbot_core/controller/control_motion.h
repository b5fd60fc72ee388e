/*
 * Part of _control.c, the compiled control step: motion.py and motor.py: the behaviours of each state, and 3.4.3.4.
 *
 * Not a stand-alone header: _control.c includes it once, after its types (cstate, cparams,
 * vec2, object, perception) and the perception helpers, so that the whole step stays one
 * translation unit built with the same flags (-ffp-contract=off), statement by statement equal
 * to the Python it transcribes (see the top of _control.c).
 */

#ifndef SBOT_CONTROL_MOTION_H
#define SBOT_CONTROL_MOTION_H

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

#endif  /* SBOT_CONTROL_MOTION_H */
