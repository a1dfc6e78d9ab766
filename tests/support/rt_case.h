/*
 * rt_case.h - one flat-scene case end to end: build the components, render, check the
 * invariants (rt_check) and compare with the GEOS oracle (rt_geos); and shrinking a failing
 * case to a small reproducer that fails the same way.
 *
 * Ownership: nothing is retained; the caller owns the scene, the GEOS wrapper and the renderer.
 *
 * Errors: rt_case_run reports the stage that failed and its message in *out; it returns the
 * stage (RT_OK = 0).
 */
#ifndef RT_CASE_H
#define RT_CASE_H

#include "rt_check.h"
#include "rt_flat.h"
#include "rt_geos.h"

enum {
    RT_OK = 0,
    RT_BUILD = 1,  /* hp_builder_* rejected the scene */
    RT_RENDER = 2, /* hp_render rejected it */
    RT_CHECK = 3,  /* an invariant of the output is broken */
    RT_ORACLE = 4, /* the visible regions differ from the oracle */
    RT_GEOS = 5,   /* GEOS itself failed (not a renderer fault) */
    RT_CRASH = 6,  /* the process died (rt_case_run_isolated only): a memory error, an abort */
};

typedef struct rt_case_result {
    int stage;
    int code; /* the HP_E* code for RT_BUILD and RT_RENDER */
    char msg[512];
    hp_stats stats;
} rt_case_result;

const char *rt_stage_name(int stage);

/* tol: relative area tolerance (of the bbox area); o collects the largest difference seen. */
int rt_case_run(rt_geos *g, hp_renderer *r, const rt_flat *s, unsigned build_options, rt_oracle *o,
                rt_case_result *out);

/* rt_case_run in a child process, so that a crash becomes RT_CRASH instead of killing us. */
int rt_case_run_isolated(rt_geos *g, hp_renderer *r, const rt_flat *s, unsigned build_options,
                         double tol, rt_case_result *out);

/*
 * Greedily removes polygons, rings and vertices of s while rt_case_run still fails at `stage`
 * (a failure of another kind, e.g. an input made invalid by a removal, is not kept). With
 * `isolated`, every attempt runs in a child process (needed to shrink crashes).
 */
void rt_case_shrink(rt_geos *g, hp_renderer *r, rt_flat *s, unsigned build_options, double tol,
                    int stage, int isolated);

#endif
