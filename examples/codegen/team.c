/*
 * team.c: the paper's six generated supervisors used together, as a plain-C robot stack
 * would use them (written by hand; docs/deploy.md, section 2).
 *
 * An event of the team may happen when every supervisor whose alphabet holds it enables
 * it; after an event happened, every supervisor that knows it takes it.  Events are
 * looked up by their team names (uav.arm, ugv1.start_mission...), once per event.
 *
 * Build and run from examples/codegen/:
 *   cc -std=c99 -Wall -Werror -Ic -o team team.c c/S_A1.c c/S_A2.c c/S_A3.c \
 *      c/S_B1.c c/S_B2.c c/S_B3.c
 *   printf 'uav.arm\nuav.arm\n' | ./team
 * Input: one team event name per line.  Output per line: the event, "accepted" or
 * "refused" (the supervisors had not enabled it), and the supervisors' current states.
 * tests/test_codegen.py compiles this file and compares it with the engine.
 */

#include <stdio.h>
#include <string.h>

#include "S_A1.h"
#include "S_A2.h"
#include "S_A3.h"
#include "S_B1.h"
#include "S_B2.h"
#include "S_B3.h"

struct supervisor {
    int n_events;
    const char *(*event_name)(int);
    const char *(*state_name)(int);
    int (*state)(void);
    int (*allows)(int);
    int (*step)(int);
    void (*reset)(void);
};

static const struct supervisor team[] = {
    {S_A1_N_EVENTS, S_A1_event_name, S_A1_state_name, S_A1_state, S_A1_allows, S_A1_step,
     S_A1_reset},
    {S_A2_N_EVENTS, S_A2_event_name, S_A2_state_name, S_A2_state, S_A2_allows, S_A2_step,
     S_A2_reset},
    {S_A3_N_EVENTS, S_A3_event_name, S_A3_state_name, S_A3_state, S_A3_allows, S_A3_step,
     S_A3_reset},
    {S_B1_N_EVENTS, S_B1_event_name, S_B1_state_name, S_B1_state, S_B1_allows, S_B1_step,
     S_B1_reset},
    {S_B2_N_EVENTS, S_B2_event_name, S_B2_state_name, S_B2_state, S_B2_allows, S_B2_step,
     S_B2_reset},
    {S_B3_N_EVENTS, S_B3_event_name, S_B3_state_name, S_B3_state, S_B3_allows, S_B3_step,
     S_B3_reset},
};
#define N_SUPERVISORS ((int)(sizeof team / sizeof team[0]))

/* The index of team event `name` in supervisor `s`, or -1 if it is not in its alphabet. */
static int index_in(const struct supervisor *s, const char *name)
{
    int e;
    for (e = 0; e < s->n_events; ++e) {
        if (strcmp(s->event_name(e), name) == 0) {
            return e;
        }
    }
    return -1;
}

int main(void)
{
    char line[256];
    int k;
    for (k = 0; k < N_SUPERVISORS; ++k) {
        team[k].reset();
    }
    while (fgets(line, sizeof line, stdin) != NULL) {
        int index[N_SUPERVISORS];
        int ok = 1;
        line[strcspn(line, "\r\n")] = '\0';
        for (k = 0; k < N_SUPERVISORS; ++k) {
            index[k] = index_in(&team[k], line);
            if (index[k] >= 0 && !team[k].allows(index[k])) {
                ok = 0; /* this supervisor disables the event now */
            }
        }
        for (k = 0; k < N_SUPERVISORS; ++k) {
            if (index[k] >= 0) {
                (void)team[k].step(index[k]); /* the event happened: follow it */
            }
        }
        printf("%s %s", line, ok ? "accepted" : "refused");
        for (k = 0; k < N_SUPERVISORS; ++k) {
            printf(" %s", team[k].state_name(team[k].state()));
        }
        printf("\n");
    }
    return 0;
}
