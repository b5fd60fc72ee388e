/*
 * Part of _control.c, the compiled control step: transitions.py: conditions 1-10 (Tables 3.1-3.2).
 *
 * Not a stand-alone header: _control.c includes it once, after its types (cstate, cparams,
 * vec2, object, perception) and the perception helpers, so that the whole step stays one
 * translation unit built with the same flags (-ffp-contract=off), statement by statement equal
 * to the Python it transcribes (see the top of _control.c).
 */

#ifndef SBOT_CONTROL_TRANSITIONS_H
#define SBOT_CONTROL_TRANSITIONS_H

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
    }
    if ((double)unseen >= q->orphan_steps) {      /* not in the source; the prey or not */
        *condition = COND_LINK_LOST;
        return released;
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

#endif  /* SBOT_CONTROL_TRANSITIONS_H */
